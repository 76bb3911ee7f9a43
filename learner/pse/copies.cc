#include "learner/pse/copies.h"

#include "learner/pse/augment.h"
#include "learner/pse/consistency.h"

namespace pse::learner {

ActionCarry::ActionCarry(const sim::TaskSpec& spec, const symmetry::GroupElement& g)
    : action_map_(DiscreteActionMap(spec, g)) {
  if (spec.action.num_actions <= 0) matrix_ = CarryMatrix(spec, g);
}

torch::Tensor ActionCarry::operator()(const torch::Tensor& x) const {
  return matrix_.defined() ? x.mm(matrix_) : CarryActionColumns(x, action_map_);
}

}  // namespace pse::learner
