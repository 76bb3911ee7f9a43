#include "replay/chunk_check.h"

#include <cmath>

namespace pse::replay {
namespace {

template <typename Field>
bool AllFinite(const Field& f) {
  for (float v : f) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

ChunkSpec ChunkSpecFor(const std::string& run_id, const sim::TaskSpec& task, bool whole_episodes) {
  ChunkSpec s;
  s.whole_episodes = whole_episodes;
  s.run_id = run_id;
  s.task = task.task;
  s.agents = task.num_agents;
  s.obs_dim = task.obs_dim;
  s.state_dim = task.state_dim;
  s.action_dim = task.action.dim;
  s.num_actions = task.action.num_actions;
  return s;
}

std::string CheckChunk(const proto::TrajectoryChunk& c, const ChunkSpec& s, std::string* detail) {
  if (c.run_id() != s.run_id) {
    *detail = "chunk of run '" + c.run_id() + "'";
    return reject::kForeignRun;
  }
  if (c.task() != s.task) {
    *detail = "chunk of task " + std::to_string(static_cast<int>(c.task()));
    return reject::kUnknownTask;
  }
  const long t = c.num_steps(), n = c.num_agents();
  const bool dims_match = static_cast<int>(c.num_agents()) == s.agents && static_cast<int>(c.obs_dim()) == s.obs_dim &&
                          static_cast<int>(c.state_dim()) == s.state_dim && static_cast<int>(c.action_dim()) == s.action_dim;
  const bool sizes_match = t > 0 && c.states_size() == t * s.state_dim && c.observations_size() == t * n * s.obs_dim &&
                           c.actions_size() == t * n * s.action_dim &&
                           (c.log_probs_size() == t * n || (s.whole_episodes && c.log_probs_size() == 0)) &&
                           c.rewards_size() == t * n && c.dones_size() == t &&
                           (c.next_state_size() == 0 || c.next_state_size() == s.state_dim);
  if (!dims_match || !sizes_match) {
    *detail = "arrays do not match " + std::to_string(t) + " steps of the task's sizes (agents " +
              std::to_string(s.agents) + ", obs " + std::to_string(s.obs_dim) + ", state " +
              std::to_string(s.state_dim) + ", action " + std::to_string(s.action_dim) + ")";
    return reject::kBadShape;
  }
  if (!AllFinite(c.states()) || !AllFinite(c.observations()) || !AllFinite(c.actions()) || !AllFinite(c.log_probs()) ||
      !AllFinite(c.rewards()) || !AllFinite(c.values()) || !AllFinite(c.next_state()) ||
      !AllFinite(c.next_observations()) || !AllFinite(c.team_rewards())) {
    *detail = "NaN or infinite value";
    return reject::kNonFinite;
  }
  if (s.num_actions > 0) {
    for (float a : c.actions()) {
      if (a < 0 || a >= s.num_actions || a != std::floor(a)) {
        *detail = "action " + std::to_string(a) + " is not an index in [0, " + std::to_string(s.num_actions) + ")";
        return reject::kBadAction;
      }
    }
  }
  return "";
}

bool StepsChecked(const std::string& reason) {
  return reason == reject::kNonFinite || reason == reject::kBadAction;  // Found after the shape check.
}

bool VersionAhead(uint64_t chunk_version, std::optional<uint64_t> learner_version, std::string* detail) {
  if (!learner_version || chunk_version <= *learner_version + 1) return false;
  *detail = "policy version " + std::to_string(chunk_version) + " is ahead of the learner's newest, " +
            std::to_string(*learner_version);
  return true;
}

}  // namespace pse::replay
