#include "rollout/episode_check.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace pse::rollout {

void CheckEpisode(const proto::TrajectoryChunk& c, const sim::TaskSpec& spec) {
  const long T = c.num_steps(), N = spec.num_agents, O = spec.obs_dim, S = spec.state_dim, A = spec.action.dim;
  auto fail = [&](const std::string& what) { throw Error("episode from " + (c.actor_id().empty() ? std::string("?") : c.actor_id()) + ": " + what); };
  if (c.task() != spec.task) fail("of another task");
  if (T < 1) fail("has no steps");
  if (long(c.num_agents()) != N || long(c.obs_dim()) != O || long(c.state_dim()) != S || long(c.action_dim()) != A) {
    fail("sizes do not match the task's (agents, obs, state, action)");
  }
  if (c.states_size() != T * S || c.observations_size() != T * N * O || c.actions_size() != T * N * A ||
      c.rewards_size() != T * N || c.team_rewards_size() != T || c.dones_size() != T) {
    fail("per-step arrays do not hold num_steps steps");
  }
  if (c.next_state_size() != S || c.next_observations_size() != N * O) fail("lacks the final state or observations");
  for (long t = 0; t + 1 < T; ++t) {
    if (c.dones(static_cast<int>(t))) fail("goes on after its episode ended");
  }
  if (!c.dones(static_cast<int>(T - 1))) fail("is not a whole episode (its last step is not an end)");
  for (const auto* field : {&c.states(), &c.observations(), &c.actions(), &c.team_rewards(), &c.next_state(),
                            &c.next_observations()}) {
    for (float v : *field) {
      if (!std::isfinite(v)) fail("holds NaN or infinite values");
    }
  }
}

}  // namespace pse::rollout
