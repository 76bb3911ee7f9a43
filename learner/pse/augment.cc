#include "learner/pse/augment.h"

#include <cmath>
#include <string>
#include <utility>

#include "core/error.h"

namespace pse::learner {
namespace {

// Every group action on a layout moves each value to one place and at most
// negates it (quarter turns, reflections, image rot90s, agent relabelling):
// out[j] = sign[j]·in[source[j]], exactly. Found by applying g once to a row
// that holds its own 1-based indices; then a batch is one signed column
// gather (column-major: each column contiguous) instead of one Apply per row.
// A layout whose action were anything else falls back to the per-row Apply.
Eigen::MatrixXf TransformRows(const symmetry::Layout& row_layout, const symmetry::GroupElement& g,
                              const Eigen::MatrixXf& rows) {
  const Eigen::Index n = rows.cols();
  Eigen::VectorXd numbered = Eigen::VectorXd::LinSpaced(n, 1.0, static_cast<double>(n));
  const Eigen::VectorXd image = g.Apply(row_layout, numbered);
  bool signed_gather = true;
  for (Eigen::Index j = 0; j < n && signed_gather; ++j) {
    const double a = std::abs(image(j));
    signed_gather = a >= 1 && a <= static_cast<double>(n) && a == std::round(a);
  }
  Eigen::MatrixXf out(rows.rows(), n);
  if (!signed_gather) {
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
      out.row(r) = g.Apply(row_layout, Eigen::VectorXf(rows.row(r).transpose())).transpose();
    }
    return out;
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Index source = static_cast<Eigen::Index>(std::abs(image(j))) - 1;
    if (image(j) > 0) {
      out.col(j) = rows.col(source);
    } else {
      out.col(j) = -rows.col(source);
    }
  }
  return out;
}

// g's spatial part with the relabelling that keeps agents with fixed roles on
// their own blocks: σ(i) is the agent whose anchor is g's image of agent i's.
symmetry::GroupElement Relabelled(const sim::TaskSpec& spec, const symmetry::GroupElement& g) {
  const int n = spec.state_layout.agents;
  if (spec.agent_anchors.empty()) return g.SpatialPart(n);
  std::vector<int> sigma(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d image = g.Transform2(spec.agent_anchors.at(static_cast<size_t>(i)));
    for (int j = 0; j < n; ++j) {
      if ((spec.agent_anchors[static_cast<size_t>(j)] - image).norm() < 1e-9) sigma[static_cast<size_t>(i)] = j;
    }
    if (sigma[static_cast<size_t>(i)] < 0) {
      throw Error(spec.name + ": agent " + std::to_string(i) + "'s anchor has no image under " + g.Label());
    }
  }
  return symmetry::GroupElement(g.quarter_turns(), std::move(sigma), g.reflected());
}

}  // namespace

Eigen::MatrixXf TransformObservations(const sim::TaskSpec& spec, const symmetry::GroupElement& g,
                                      const Eigen::MatrixXf& obs) {
  return TransformRows(spec.obs_layout, g.SpatialPart(spec.obs_layout.agents), obs);
}

Eigen::MatrixXf TransformStates(const sim::TaskSpec& spec, const symmetry::GroupElement& g,
                                const Eigen::MatrixXf& states) {
  return TransformRows(spec.state_layout, Relabelled(spec, g), states);
}

Eigen::MatrixXf TransformActions(const sim::TaskSpec& spec, const symmetry::GroupElement& spatial,
                                 const Eigen::MatrixXf& actions) {
  symmetry::ActionLayout one = spec.action;
  one.agents = 1;
  const symmetry::GroupElement g = spatial.SpatialPart(1);
  Eigen::MatrixXf out(actions.rows(), actions.cols());
  for (Eigen::Index r = 0; r < actions.rows(); ++r) out.row(r) = g.ApplyActions(one, actions.row(r));
  return out;
}

std::vector<int64_t> DiscreteActionMap(const sim::TaskSpec& spec, const symmetry::GroupElement& g) {
  std::vector<int64_t> map;
  if (spec.action.num_actions == 0) return map;
  for (int a = 0; a < spec.action.num_actions; ++a) map.push_back(g.MapDiscreteAction(spec.action, a));
  return map;
}

}  // namespace pse::learner
