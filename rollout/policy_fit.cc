#include "rollout/policy_fit.h"

#include <string>

#include "core/error.h"

namespace pse::rollout {

void CheckPolicyFitsTask(const proto::ModelSpec& policy, const sim::TaskSpec& task) {
  const bool discrete = task.action.num_actions > 0;
  const int action_size = discrete ? task.action.num_actions : task.action.dim;
  auto fail = [&](const std::string& what, uint32_t got, int want) {
    throw Error("the weights are for " + what + " " + std::to_string(got) + ", task " + task.name + " has " +
                std::to_string(want));
  };
  if (static_cast<int>(policy.obs_dim()) != task.obs_dim) fail("observations of size", policy.obs_dim(), task.obs_dim);
  if (policy.has_obs_slots() && policy.obs_slots() != task.obs_layout.Signature()) {
    throw Error("the weights were trained on observations laid out as " + policy.obs_slots() + ", task " + task.name +
                " gives " + task.obs_layout.Signature() +
                " (same size, other meaning: pass the run's --config; formation change: env.formation_change.body_frame)");
  }
  if (policy.discrete_actions() != discrete) {
    throw Error(std::string("the weights are for ") + (policy.discrete_actions() ? "discrete" : "continuous") +
                " actions, task " + task.name + " takes " + (discrete ? "discrete" : "continuous") + " ones");
  }
  if (static_cast<int>(policy.action_dim()) != action_size) fail("actions of size", policy.action_dim(), action_size);
  if (policy.num_agents() != 0 && static_cast<int>(policy.num_agents()) != task.num_agents) {
    fail("a team of", policy.num_agents(), task.num_agents);
  }
}

}  // namespace pse::rollout
