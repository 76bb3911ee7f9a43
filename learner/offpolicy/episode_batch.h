// A sampled batch of whole episodes as the off-policy learners read it:
// padded to the longest episode, with a mask, rows in a fixed order; its copy
// under a group element (PSE's augmentation of off-policy data); and joining
// two batches. Plain Eigen; pure functions, thread-safe.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "learner/pse/element_draw.h"
#include "proto/trajectory.pb.h"
#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::learner {

// B episodes, T = the longest one's steps, N agents. Step t of episode b has
// state row b·(T+1) + t and agent rows ((b·(T+1) + t)·N + i); t = T_b is the
// state and observations after the episode's last step. Rows past an
// episode's end are zero and masked.
struct EpisodeBatch {
  int episodes = 0, steps = 0, agents = 0;
  Eigen::MatrixXf obs;       // B·(T+1)·N × obs_dim.
  Eigen::MatrixXf states;    // B·(T+1) × state_dim.
  Eigen::MatrixXf actions;   // B·T·N × action_dim (discrete: the index).
  Eigen::VectorXf rewards;   // B·T, the team reward.
  Eigen::VectorXf terminal;  // B·T, 1 at a step after which targets do not bootstrap: a task's end, or any
                             // episode end when the state carries t / T (spec.state_has_episode_progress).
  Eigen::VectorXf mask;      // B·T, 1 for real steps.

  int step_rows() const { return episodes * steps; }
};

// Throws pse::Error (rollout::CheckEpisode's message) for a chunk that is not
// a whole episode of the task.
EpisodeBatch BatchFromEpisodes(const std::vector<proto::TrajectoryChunk>& episodes, const sim::TaskSpec& spec);

// (g·o, g·s, g·a, r, g·s′) for every step; padded rows stay zero.
EpisodeBatch TransformEpisodes(const sim::TaskSpec& spec, const symmetry::GroupElement& g, const EpisodeBatch& batch);

// The episodes of `a` then of `b` (same T and N).
EpisodeBatch JoinEpisodes(const EpisodeBatch& a, const EpisodeBatch& b);

// What an off-policy update trains on under its PSE draw: [batch; its copy
// under the drawn g] when the draw transforms, else the batch alone (QMIX
// and MADDPG).
EpisodeBatch BatchUnderDraw(const sim::TaskSpec& spec, const std::vector<symmetry::GroupElement>& elements,
                            const SymmetryDraw& draw, const EpisodeBatch& batch);

}  // namespace pse::learner
