// Symmetry augmentation of on-policy data: a batch transformed by a group
// element through the task's layouts (g·o, g·s, g·a), rows in the same order,
// so each transformed row pairs with its original's advantage and return.
// Plain Eigen; thread-safe.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::learner {

// Rotates every agent-sample row (the permutation part is the identity: with a
// shared actor and observations invariant to relabelling, a permutation only
// reorders rows).
Eigen::MatrixXf TransformObservations(const sim::TaskSpec& spec, int quarter_turns, const Eigen::MatrixXf& obs);
Eigen::MatrixXf TransformStates(const sim::TaskSpec& spec, int quarter_turns, const Eigen::MatrixXf& states);
Eigen::MatrixXf TransformActions(const sim::TaskSpec& spec, int quarter_turns, const Eigen::MatrixXf& actions);

// For discrete actions: index map m with π_g(m[j]) = π(j) carried through g,
// i.e. the action a quarter-turned `quarter_turns` times. Empty otherwise.
std::vector<int64_t> DiscreteActionMap(const sim::TaskSpec& spec, int quarter_turns);

}  // namespace pse::learner
