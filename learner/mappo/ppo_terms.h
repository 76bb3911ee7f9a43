// The loss terms of MAPPO (DESIGN.md §1) as small LibTorch functions that the
// tests check on hand-computed tensors; PSE's consistency terms, shared with
// the other learners, are in learner/pse/consistency.h.
// Every function returns a scalar mean over its rows. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace pse::learner {

// Elementwise Huber loss of `error` with threshold `delta`.
torch::Tensor Huber(const torch::Tensor& error, double delta);

// PPO's clipped surrogate, as a loss: −mean(min(r·A, clip(r, 1±ε)·A)).
torch::Tensor ClippedSurrogateLoss(const torch::Tensor& ratio, const torch::Tensor& advantages, double clip);

// The weight of decoupled PPO (Hilton et al., "Batch size-invariance for
// policy optimization", 2022) for data acted by an older policy than the
// learner's at the update's start (the proximal policy): the ratio is then
// clipped against π_prox, and each sample's advantage weighted by
// π_prox / π_behaviour, truncated at `max_weight` as V-trace truncates.
// Equal log-probs give weight 1: plain PPO.
torch::Tensor BehaviourWeights(const torch::Tensor& proximal_logp, const torch::Tensor& behaviour_logp, double max_weight);

// The reference MAPPO value loss: mean(max(Huber(V − R), Huber(V_clip − R))),
// V_clip = V_old + clip(V − V_old, ±ε).
torch::Tensor ClippedValueLoss(const torch::Tensor& values, const torch::Tensor& old_values,
                               const torch::Tensor& returns, double clip, double huber_delta);

// log π(a) of a categorical (logits: batch × A, actions: batch integer) and its entropy.
torch::Tensor CategoricalLogProb(const torch::Tensor& logits, const torch::Tensor& actions);
torch::Tensor CategoricalEntropy(const torch::Tensor& logits);
// log π(a) of a diagonal Gaussian (mean: batch × D, actions: batch × D) and its entropy.
torch::Tensor GaussianLogProb(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& actions);
torch::Tensor GaussianEntropy(const torch::Tensor& log_std);

}  // namespace pse::learner
