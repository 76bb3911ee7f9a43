#include "learner/mappo/ppo_terms.h"

#include <cmath>

#include "nn/eigen_log_softmax.h"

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

torch::Tensor BehaviourWeights(const torch::Tensor& proximal_logp, const torch::Tensor& behaviour_logp, double max_weight) {
  return torch::clamp(torch::exp(proximal_logp - behaviour_logp), 0.0, max_weight);
}

torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values, const torch::Tensor& returns,
                               double clip, double huber_delta) {
  const torch::Tensor clipped = old_values + torch::clamp(values - old_values, -clip, clip);
  return torch::max(Huber(values - returns, huber_delta), Huber(clipped - returns, huber_delta)).mean();
}

torch::Tensor CategoricalLogProb(const torch::Tensor& logits, const torch::Tensor& actions) {
  return nn::EigenLogSoftmax(logits).gather(1, actions.to(torch::kLong).view({-1, 1})).squeeze(1);
}

torch::Tensor CategoricalEntropy(const torch::Tensor& logits) {
  const torch::Tensor log_p = nn::EigenLogSoftmax(logits);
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
