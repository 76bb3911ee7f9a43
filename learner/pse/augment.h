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

// Transforms every agent-sample row by g's spatial part (rotation and
// reflection; g's permutation is left out: with a shared actor and
// observations invariant to relabelling, a permutation only reorders rows).
Eigen::MatrixXf TransformObservations(const sim::TaskSpec& spec, const symmetry::GroupElement& g, const Eigen::MatrixXf& obs);
// Transforms every global-state row by g's spatial part and, for agents with
// fixed roles (spec.agent_anchors), the relabelling that puts each agent back
// on its own block: g·s is then a state the task produces (formation change:
// block i's goal stays slot i's). Throws pse::Error if the anchors are not
// symmetric under g.
Eigen::MatrixXf TransformStates(const sim::TaskSpec& spec, const symmetry::GroupElement& g, const Eigen::MatrixXf& states);
Eigen::MatrixXf TransformActions(const sim::TaskSpec& spec, const symmetry::GroupElement& g, const Eigen::MatrixXf& actions);

// For discrete actions: index map m with π_g(m[j]) = π(j) carried through g,
// i.e. m[j] is the image of action j under g. Empty otherwise.
std::vector<int64_t> DiscreteActionMap(const sim::TaskSpec& spec, const symmetry::GroupElement& g);

}  // namespace pse::learner
