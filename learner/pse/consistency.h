// PSE's symmetry consistency terms (paper Eqs. 5–6, supplement Eq. 10) and
// the maps that carry a network's outputs through g, shared by MAPPO, QMIX
// and MADDPG. Each term is 0 for an equivariant (or invariant) network.
// Every function returns a scalar mean over its rows. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <vector>

#include "learner/pse/element_draw.h"
#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::learner {

// PSE's one weighting of the consistency terms, for every learner: of the
// draws of one update, each with a consistency term adds λ2_g / n · term(k)
// to `loss`, n the number of such draws (MAPPO may draw several; QMIX and
// MADDPG one). Returns the terms' plain mean for the stats, undefined when
// no draw has a term (then `term` is never called).
torch::Tensor AddConsistencyTerms(torch::Tensor* loss, const std::vector<SymmetryDraw>& draws,
                                  const std::function<torch::Tensor(size_t k)>& term);

// Per-action columns (logits, Q-values: batch × A) expressed in g's frame:
// carried[:, map[a]] = x[:, a], with map = DiscreteActionMap(spec, g).
torch::Tensor CarryActionColumns(const torch::Tensor& per_action, const std::vector<int64_t>& action_map);

// Continuous actions transform linearly under g (world-frame vectors turn and
// mirror, wheel commands swap): a row μ is carried to μ·C, with C's rows the
// images of the unit actions under TransformActions.
torch::Tensor CarryMatrix(const sim::TaskSpec& spec, const symmetry::GroupElement& g);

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

// S_V = mean((V(s) − V(g·s))²); also QMIX's and MADDPG's
// E[(Q(s, a) − Q(g·s, g·a))²] on joint values.
torch::Tensor ValueConsistency(const torch::Tensor& values, const torch::Tensor& values_transformed);

// QMIX's per-agent term: mean over rows and actions of (Q(g·o)[g·a] − Q(o)[a])².
torch::Tensor QValueConsistency(const torch::Tensor& q_transformed, const torch::Tensor& q_original,
                                const std::vector<int64_t>& action_map);

// MADDPG's actor term: mean over rows of ‖μ(g·o) − g·μ(o)‖².
torch::Tensor ActionConsistency(const torch::Tensor& actions_transformed, const torch::Tensor& actions_original_carried);

}  // namespace pse::learner
