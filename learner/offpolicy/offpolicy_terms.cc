#include "learner/offpolicy/offpolicy_terms.h"

#include "core/error.h"

namespace pse::learner {

torch::Tensor DoubleQ(const torch::Tensor& online_next, const torch::Tensor& target_next) {
  const int64_t last = online_next.dim() - 1;
  const torch::Tensor best = online_next.detach().argmax(last, /*keepdim=*/true);
  return target_next.gather(last, best).squeeze(last);
}

torch::Tensor TdTargets(const torch::Tensor& rewards, const torch::Tensor& terminal, const torch::Tensor& next_values,
                        double gamma) {
  return (rewards + gamma * (1.0 - terminal) * next_values).detach();
}

torch::Tensor MaskedMeanSquare(const torch::Tensor& error, const torch::Tensor& mask) {
  return (error * mask).pow(2).sum() / mask.sum().clamp_min(1.0);
}

torch::Tensor StraightThroughGumbel(const torch::Tensor& logits) {
  return torch::nn::functional::gumbel_softmax(logits,
                                               torch::nn::functional::GumbelSoftmaxFuncOptions().tau(1.0).hard(true).dim(-1));
}

RewardScalerImpl::RewardScalerImpl()
    : mean_(register_buffer("mean", torch::zeros({}, torch::kFloat64))),
      var_(register_buffer("var", torch::ones({}, torch::kFloat64))),
      count_(register_buffer("count", torch::zeros({}, torch::kFloat64))) {}

void RewardScalerImpl::Observe(const torch::Tensor& rewards) {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = rewards.detach().to(torch::kFloat64).reshape({-1});
  const int64_t n = x.numel();
  if (n == 0) return;
  const torch::Tensor batch_mean = x.mean(), batch_var = x.var(/*unbiased=*/false);
  const torch::Tensor total = count_ + n;
  const torch::Tensor delta = batch_mean - mean_;
  const torch::Tensor m2 = var_ * count_ + batch_var * n + delta.pow(2) * count_ * n / total;
  mean_.add_(delta * n / total);
  var_.copy_(m2 / total);
  count_.copy_(total);
}

torch::Tensor RewardScalerImpl::Standardise(const torch::Tensor& rewards) const {
  return ((rewards.to(torch::kFloat64) - mean_) / (var_ + 1e-8).sqrt()).to(rewards.scalar_type());
}

void PolyakUpdate(const torch::nn::Module& source, torch::nn::Module& target, double tau) {
  torch::NoGradGuard no_grad;
  const auto from = source.named_parameters();
  for (auto& p : target.named_parameters()) {
    const torch::Tensor* s = from.find(p.key());
    if (s == nullptr) throw Error("learner: target network has no source parameter '" + p.key() + "'");
    p.value().mul_(1.0 - tau).add_(*s, tau);
  }
}

void HardUpdate(const torch::nn::Module& source, torch::nn::Module& target) { PolyakUpdate(source, target, 1.0); }

}  // namespace pse::learner
