// MADDPG (Lowe et al. 2017) with PSE: one decentralised actor shared by the
// homogeneous agents and one centralised critic Q(s, a₁…a_N) on the team
// reward. Discrete actions: Gumbel-softmax (straight-through) actors, which
// act by sampling their softmax; continuous ones (wheel speeds): tanh-squashed
// deterministic actors with Gaussian exploration noise. Target networks by
// Polyak averaging (τ). Each agent's actor loss is −Q(s, a₋ᵢ, μ(oᵢ)) with the
// other agents' actions from the batch. PSE (supplement Eq. 10): with
// probability λ1 the batch is joined by its copy under g; λ2·(E[(Q(s, a) −
// Q(g·s, g·a))²] + E[‖μ(g·o) − g·μ(o)‖²]) (discrete: on the action
// probabilities). Includes no LibTorch (pimpl).
#pragma once

#include <memory>

#include "learner/offpolicy/offpolicy_learner.h"

namespace pse::learner {

std::unique_ptr<OffPolicyLearner> MakeMaddpgLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);

}  // namespace pse::learner
