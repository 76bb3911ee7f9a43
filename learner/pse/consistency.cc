#include "learner/pse/consistency.h"

#include "learner/pse/augment.h"
#include "learner/tensors.h"
#include "nn/eigen_log_softmax.h"

namespace pse::learner {

torch::Tensor AddConsistencyTerms(torch::Tensor* loss, const std::vector<SymmetryDraw>& draws,
                                  const std::function<torch::Tensor(size_t k)>& term) {
  int with_term = 0;
  for (const SymmetryDraw& d : draws) with_term += d.consistency() ? 1 : 0;
  torch::Tensor sum;
  for (size_t k = 0; k < draws.size(); ++k) {
    if (!draws[k].consistency()) continue;
    const torch::Tensor t = term(k);
    *loss = *loss + (draws[k].loss_weight / with_term) * t;
    sum = sum.defined() ? sum + t : t;
  }
  if (with_term > 1) sum = sum / static_cast<double>(with_term);
  return sum;
}

torch::Tensor CarryActionColumns(const torch::Tensor& x, const std::vector<int64_t>& map) {
  std::vector<int64_t> inverse(map.size());
  for (size_t a = 0; a < map.size(); ++a) inverse[static_cast<size_t>(map[a])] = static_cast<int64_t>(a);
  return x.index_select(1, torch::tensor(inverse, torch::kLong));
}

torch::Tensor CarryMatrix(const sim::TaskSpec& spec, const symmetry::GroupElement& g) {
  return ToTensor(TransformActions(spec, g, Eigen::MatrixXf::Identity(spec.action.dim, spec.action.dim)));
}

torch::Tensor CategoricalConsistency(const torch::Tensor& logits_g, const torch::Tensor& logits, const std::vector<int64_t>& map) {
  // The original policy expressed in g's frame against the policy at g·o.
  const torch::Tensor carried = CarryActionColumns(nn::EigenLogSoftmax(logits), map);
  const torch::Tensor log_q = nn::EigenLogSoftmax(logits_g);
  return (log_q.exp() * (log_q - carried)).sum(-1).mean();
}

torch::Tensor GaussianConsistency(const torch::Tensor& mean_g, const torch::Tensor& mean_carried, const torch::Tensor& log_std) {
  // σ is detached: through it the KL would only shrink by widening the policy,
  // an entropy bonus proportional to the equivariance error.
  return ((mean_g - mean_carried).pow(2) / (2.0 * torch::exp(2.0 * log_std.detach()))).sum(-1).mean();
}

torch::Tensor ValueConsistency(const torch::Tensor& values, const torch::Tensor& values_g) {
  return (values - values_g).pow(2).mean();
}

torch::Tensor QValueConsistency(const torch::Tensor& q_g, const torch::Tensor& q, const std::vector<int64_t>& map) {
  return (q_g - CarryActionColumns(q, map)).pow(2).mean();
}

torch::Tensor ActionConsistency(const torch::Tensor& actions_g, const torch::Tensor& actions_carried) {
  return (actions_g - actions_carried).pow(2).sum(-1).mean();
}

}  // namespace pse::learner
