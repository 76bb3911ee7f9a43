#include "learner/augment.h"

namespace pse::learner {
namespace {

Eigen::MatrixXf RotateRows(const symmetry::Layout& row_layout, int q, const Eigen::MatrixXf& rows) {
  const symmetry::GroupElement g = symmetry::GroupElement::Rotation(q, row_layout.agents);
  Eigen::MatrixXf out(rows.rows(), rows.cols());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    out.row(r) = g.Apply(row_layout, Eigen::VectorXf(rows.row(r).transpose())).transpose();
  }
  return out;
}

}  // namespace

Eigen::MatrixXf TransformObservations(const sim::TaskSpec& spec, int q, const Eigen::MatrixXf& obs) {
  return RotateRows(spec.obs_layout, q, obs);
}

Eigen::MatrixXf TransformStates(const sim::TaskSpec& spec, int q, const Eigen::MatrixXf& states) {
  return RotateRows(spec.state_layout, q, states);
}

Eigen::MatrixXf TransformActions(const sim::TaskSpec& spec, int q, const Eigen::MatrixXf& actions) {
  symmetry::ActionLayout one = spec.action;
  one.agents = 1;
  const symmetry::GroupElement g = symmetry::GroupElement::Rotation(q, 1);
  Eigen::MatrixXf out(actions.rows(), actions.cols());
  for (Eigen::Index r = 0; r < actions.rows(); ++r) out.row(r) = g.ApplyActions(one, actions.row(r));
  return out;
}

std::vector<int64_t> DiscreteActionMap(const sim::TaskSpec& spec, int q) {
  std::vector<int64_t> map;
  if (spec.action.num_actions == 0) return map;
  const symmetry::GroupElement g = symmetry::GroupElement::Rotation(q, 1);
  for (int a = 0; a < spec.action.num_actions; ++a) map.push_back(g.RotateDiscreteAction(spec.action, a));
  return map;
}

}  // namespace pse::learner
