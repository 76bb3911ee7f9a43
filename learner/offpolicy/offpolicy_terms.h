// The loss pieces QMIX and MADDPG share, as small LibTorch functions that the
// tests check on hand-made tensors: double-Q values, one-step TD targets over
// masked episodes, and target-network updates. Includes LibTorch.
#pragma once

#include <torch/torch.h>

namespace pse::learner {

// Double Q (van Hasselt et al.): the target network's value of the online
// network's greedy action. online_next, target_next: … × A → ….
torch::Tensor DoubleQ(const torch::Tensor& online_next, const torch::Tensor& target_next);

// y = r + γ·(1 − terminal)·next: no bootstrap after a task's end, a
// bootstrap at a time limit. Returned without gradient.
torch::Tensor TdTargets(const torch::Tensor& rewards, const torch::Tensor& terminal, const torch::Tensor& next_values,
                        double gamma);

// Σ mask·error² / Σ mask (padded steps have mask 0 and count for nothing).
torch::Tensor MaskedMeanSquare(const torch::Tensor& error, const torch::Tensor& mask);

// A straight-through Gumbel-softmax sample of `logits` (rows × A): one-hot
// forward, the relaxed sample's gradient backward (τ = 1). Draws from
// LibTorch's global generator (seeded by the learner).
torch::Tensor StraightThroughGumbel(const torch::Tensor& logits);

// Running mean and variance of the rewards seen (Chan et al.'s parallel
// update), so TD targets are on a unit scale whatever a task's reward scale
// (EPyMARL's standardise_rewards). Kept as buffers, so the checkpoint's train
// state carries them and a resumed run standardises as before.
class RewardScalerImpl : public torch::nn::Module {
 public:
  RewardScalerImpl();
  // Folds `rewards` (real steps only, any shape) into the statistics.
  void Observe(const torch::Tensor& rewards);
  // (r − mean) / √(var + 1e-8).
  torch::Tensor Standardise(const torch::Tensor& rewards) const;

 private:
  torch::Tensor mean_, var_, count_;
};
TORCH_MODULE(RewardScaler);

// target ← source (hard), or target ← τ·source + (1 − τ)·target (Polyak), by parameter name.
void HardUpdate(const torch::nn::Module& source, torch::nn::Module& target);
void PolyakUpdate(const torch::nn::Module& source, torch::nn::Module& target, double tau);

}  // namespace pse::learner
