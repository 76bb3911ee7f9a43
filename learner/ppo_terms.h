// The loss terms of MAPPO and of PSE's symmetry consistency (DESIGN.md §1),
// as small LibTorch functions that the tests check on hand-computed tensors.
// Every function returns a scalar mean over its rows. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace pse::learner {

// Elementwise Huber loss of `error` with threshold `delta`.
torch::Tensor Huber(const torch::Tensor& error, double delta);

// PPO's clipped surrogate, as a loss: −mean(min(r·A, clip(r, 1±ε)·A)).
torch::Tensor ClippedSurrogateLoss(const torch::Tensor& ratio, const torch::Tensor& advantages, double clip);

// The reference MAPPO value loss: mean(max(Huber(V − R), Huber(V_clip − R))),
// V_clip = V_old + clip(V − V_old, ±ε).
torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values,
                               const torch::Tensor& returns, double clip, double huber_delta);

// S_π for discrete actions: mean KL[π(·|g·o) ‖ π(g⁻¹·|o)] — the distribution at
// the transformed observation against the original one with its actions
// carried through g (`action_map[a]` = g·a).
torch::Tensor CategoricalConsistency(const torch::Tensor& logits_transformed, const torch::Tensor& logits_original,
                                     const std::vector<int64_t>& action_map);

// S_π for Gaussian policies with a shared state-independent σ: the closed-form
// mean KL[N(μ_g, σ) ‖ N(g·μ, σ)] = mean Σ (μ_g − g·μ)² / (2σ²). It shapes the
// means only: no gradient reaches log σ (which it would otherwise push up).
torch::Tensor GaussianConsistency(const torch::Tensor& mean_transformed, const torch::Tensor& mean_original_carried,
                                  const torch::Tensor& log_std);

// S_V = mean((V(s) − V(g·s))²).
torch::Tensor ValueConsistency(const torch::Tensor& values, const torch::Tensor& values_transformed);

// log π(a) of a categorical (logits: batch × A, actions: batch integer) and its entropy.
torch::Tensor CategoricalLogProb(const torch::Tensor& logits, const torch::Tensor& actions);
torch::Tensor CategoricalEntropy(const torch::Tensor& logits);
// log π(a) of a diagonal Gaussian (mean: batch × D, actions: batch × D) and its entropy.
torch::Tensor GaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& actions);
torch::Tensor GaussianEntropy(const torch::Tensor& log_std);

}  // namespace pse::learner
