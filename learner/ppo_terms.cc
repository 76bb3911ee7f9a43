#include "learner/ppo_terms.h"

#include <cmath>

namespace pse::learner {

torch::Tensor Huber(const torch::Tensor& error, double delta) {
  const torch::Tensor a = error.abs();
  return torch::where(a <= delta, 0.5 * error.pow(2), delta * (a - 0.5 * delta));
}

torch::Tensor ClippedSurrogateLoss(const torch::Tensor& ratio, const torch::Tensor& adv, double clip) {
  const torch::Tensor unclipped = ratio * adv;
  const torch::Tensor clipped = torch::clamp(ratio, 1.0 - clip, 1.0 + clip) * adv;
  return -torch::min(unclipped, clipped).mean();
}

torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values, const torch::Tensor& returns,
                               double clip, double huber_delta) {
  const torch::Tensor clipped = old_values + torch::clamp(values - old_values, -clip, clip);
  return torch::max(Huber(values - returns, huber_delta), Huber(clipped - returns, huber_delta)).mean();
}

torch::Tensor CategoricalConsistency(const torch::Tensor& logits_g, const torch::Tensor& logits, const std::vector<int64_t>& map) {
  // carried[:, map[a]] = log π(a | o): the original policy expressed in g's frame.
  std::vector<int64_t> inverse(map.size());
  for (size_t a = 0; a < map.size(); ++a) inverse[static_cast<size_t>(map[a])] = static_cast<int64_t>(a);
  const torch::Tensor log_p = torch::log_softmax(logits, -1);
  const torch::Tensor carried = log_p.index_select(1, torch::tensor(inverse, torch::kLong));
  const torch::Tensor log_q = torch::log_softmax(logits_g, -1);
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

torch::Tensor CategoricalLogProb(const torch::Tensor& logits, const torch::Tensor& actions) {
  return torch::log_softmax(logits, -1).gather(1, actions.to(torch::kLong).view({-1, 1})).squeeze(1);
}

torch::Tensor CategoricalEntropy(const torch::Tensor& logits) {
  const torch::Tensor log_p = torch::log_softmax(logits, -1);
  return -(log_p.exp() * log_p).sum(-1);
}

torch::Tensor GaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& actions) {
  const torch::Tensor z = (actions - mean) / torch::exp(log_std);
  return (-0.5 * z.pow(2) - log_std - 0.5 * std::log(2 * M_PI)).sum(-1);
}

torch::Tensor GaussianEntropy(const torch::Tensor& log_std) {
  return (log_std + 0.5 * std::log(2 * M_PI * M_E)).sum();
}

}  // namespace pse::learner
