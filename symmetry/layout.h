// What a vector means to the symmetry group: which slots are 2-D world-frame
// vectors (they rotate), which are scalars (invariant), and which blocks belong
// to agents (they move under agent permutations).
//
// A vector with layout L is `agents` blocks of `agent_block`, then `shared`:
//   [agent 0 block][agent 1 block]…[agent N−1 block][shared]
// Every environment declares layouts for its state, observation and action
// vectors; group actions (group.h) are computed from them only, so no task
// writes rotation code. Plain data; thread-compatible.
#pragma once

#include <string>
#include <string>
#include <vector>

namespace pse::symmetry {

enum class Slot {
  kScalar,        // One value, unchanged by rotations and reflections (a distance).
  kVec2,          // Two values (x, y), rotated about the arena centre and
                  // reflected. Headings are unit vectors (cos θ, sin θ), so
                  // they are kVec2 as well.
  kPseudoScalar,  // One value, unchanged by rotations, negated by a reflection
                  // (a yaw rate, a signed turn).
  kSquareImage,   // Layout::image_side² values: a square image, row-major, rows
                  // along world x and columns along y about its centre pixel.
                  // A quarter turn is numpy's rot90 (pixel (r, c) → (S−1−c, r)),
                  // the reflection y → −y mirrors the columns. Grid worlds'
                  // egocentric views (wildlife).
};

struct Layout {
  int agents = 0;                 // Number of agent blocks (0 = none).
  std::vector<Slot> agent_block;  // Layout of one agent's block.
  std::vector<Slot> shared;       // Slots after the agent blocks.
  int image_side = 0;             // S of every kSquareImage slot here.

  int agent_block_size() const;
  int shared_size() const;
  int slot_size(Slot slot) const;  // Values one slot takes.
  int size_of(const std::vector<Slot>& slots) const;
  int size() const { return agents * agent_block_size() + shared_size(); }
  // One letter a slot (v vector, s scalar, p pseudo-scalar, i image), agent
  // blocks first: "8x[vvs]+vp". Equal sizes can hide different meanings (an
  // offset in the arena's frame or the robot's); equal signatures do not.
  std::string Signature() const;
};

// A layout that is `count` copies of `slot`, for building blocks:
//   Repeat(Slot::kVec2, 3) = three 2-D vectors.
std::vector<Slot> Repeat(Slot slot, int count);
// Concatenation of slot lists.
std::vector<Slot> Concat(std::vector<std::vector<Slot>> parts);

// How actions transform (DESIGN.md §1).
enum class ActionKind {
  kDiscreteDirections,  // One index per agent naming a world-frame direction;
                        // a quarter turn maps index i to quarter_turn_map[i],
                        // the reflection y → −y to reflection_map[i].
  kVec2,                // A world-frame 2-D vector per agent; it rotates and reflects.
  kBodyFrame,           // Differential-drive commands (left, right wheel speed):
                        // unchanged by rotations; a reflection swaps the wheels
                        // (discrete: index i → reflection_map[i]).
};

struct ActionLayout {
  ActionKind kind = ActionKind::kBodyFrame;
  int agents = 0;
  int dim = 1;                        // Values per agent (1 for discrete indices).
  int num_actions = 0;                // Discrete: size of the action set; 0 = continuous.
  std::vector<int> quarter_turn_map;  // Discrete directions: image of each index under +90°.
  std::vector<int> reflection_map;    // Discrete: image of each index under y → −y.
};

}  // namespace pse::symmetry
