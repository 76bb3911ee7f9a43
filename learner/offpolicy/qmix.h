// QMIX (Rashid et al. 2018) with PSE: a per-agent Q-network shared by the
// agents (an MLP: the tasks' observations carry velocities, so the agents
// need no memory, and actors evaluate it with the same Eigen path as MAPPO's
// policy), the monotonic mixer of nn/qmix_mixer.h, target networks copied
// every `target_update_interval` updates, double-Q targets, TD over whole
// episodes with masks, Adam, grad-norm clipping. PSE (supplement Eq. 10):
// with probability λ1 the batch is joined by its copy under g; the
// consistency term λ2·(E[(Q_tot(s, a) − Q_tot(g·s, g·a))²] + E[(Q_i(g·o)[g·a] −
// Q_i(o)[a])²]) ties the two. Includes no LibTorch (pimpl).
#pragma once

#include <memory>

#include "learner/offpolicy/offpolicy_learner.h"

namespace pse::learner {

// Throws pse::Error for a task without discrete actions (formation change
// needs env.discrete_wheels, which EnvOptionsFromConfig sets for QMIX).
std::unique_ptr<OffPolicyLearner> MakeQmixLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);

}  // namespace pse::learner
