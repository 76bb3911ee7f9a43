#include "learner/augment.h"

namespace pse::learner {
namespace {

Eigen::MatrixXf TransformRows(const symmetry::Layout& row_layout, const symmetry::GroupElement& spatial,
                              const Eigen::MatrixXf& rows) {
  const symmetry::GroupElement g = spatial.SpatialPart(row_layout.agents);
  Eigen::MatrixXf out(rows.rows(), rows.cols());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    out.row(r) = g.Apply(row_layout, Eigen::VectorXf(rows.row(r).transpose())).transpose();
  }
  return out;
}

}  // namespace

Eigen::MatrixXf TransformObservations(const sim::TaskSpec& spec, const symmetry::GroupElement& g,
                                      const Eigen::MatrixXf& obs) {
  return TransformRows(spec.obs_layout, g, obs);
}

Eigen::MatrixXf TransformStates(const sim::TaskSpec& spec, const symmetry::GroupElement& g,
                                const Eigen::MatrixXf& states) {
  return TransformRows(spec.state_layout, g, states);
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
