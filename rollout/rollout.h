// On-policy data: what a vector of environments produced under one policy
// version, and the collector that steps them with a policy (one forward for
// all environments per step).
//
// Rows are ordered (t, env, agent): agent-sample row ((t·E + e)·N + i), state
// row t·E + e. The collector keeps its environments between calls (episodes
// run across iterations) and resets an environment when its episode ends,
// seeding it from (seed, env index, episode count). Thread-compatible.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "core/worker_thread.h"
#include "nn/eigen_policy.h"
#include "proto/checkpoint.pb.h"
#include "sim/env.h"

namespace pse::rollout {

// One environment's simulator state before step `step` of a rollout, without
// its random stream (a paired rollout reseeds it).
struct RecordedSimState {
  int step = 0;
  proto::SimStateData state;
};

struct RolloutBatch {
  int steps = 0, envs = 0, agents = 0;
  Eigen::MatrixXf obs;          // T·E·N × obs_dim.
  Eigen::MatrixXf states;       // T·E × state_dim.
  Eigen::MatrixXf actions;      // T·E·N × action.dim.
  Eigen::VectorXf log_probs;    // T·E·N, behaviour policy.
  Eigen::VectorXf rewards;      // T·E·N.
  Eigen::VectorXf dones;        // T·E, 1 where the episode ended after step t.
  Eigen::MatrixXf next_states;  // E × state_dim: the states after the last step.
  std::vector<RecordedSimState> sim_states;  // Per env, one at a drawn step (if recorded).
  // Oldest policy version that acted in it (service batches carry their
  // chunks'); unset: the learner's current policy acted (pse train).
  std::optional<uint64_t> oldest_policy_version;

  int samples() const { return steps * envs * agents; }
};

// Envs [first, first + count) of `batch`, in the same layout: the share of
// one data-parallel learner rank (learner::RankShare over envs).
RolloutBatch SelectEnvs(const RolloutBatch& batch, int first, int count);

struct EpisodeStats {
  std::vector<double> returns;  // Team returns of episodes that ended (task's reported scale).
  std::vector<double> success;  // 1/0 per ended episode.
  int collisions = 0;
  int risky_pairs = 0;
  int steps = 0;
};

// Where a collector's time went, summed over its Collect calls.
struct CollectTiming {
  double inference_seconds = 0;  // policy.Act.
  double env_seconds = 0;        // Observe, State, Step, resets.
};

class RolloutCollector {
 public:
  RolloutCollector(proto::Task task, const sim::EnvOptions& options, int num_envs, uint64_t seed);

  // Steps every environment `steps` times with `policy`.
  RolloutBatch Collect(const nn::Policy& policy, int steps, std::mt19937_64& rng, EpisodeStats* stats);
  // For imitation: `steps` steps of every environment whose actions are the
  // task's demonstrator's (sim::Task::DemonstrationActions) at each state;
  // log_probs are 0. The demonstrator drives, or with a `driver` that
  // policy's mode does and the demonstrator only labels the states it visits
  // (DAgger: the states a learner's own mistakes lead to, and what to do there).
  RolloutBatch CollectDemonstration(int steps, EpisodeStats* stats, const nn::Policy* driver = nullptr);

  // Steps (and observes) the first half of the environments on a thread of
  // the collector's own, beside the second half: for heavy simulations
  // (Bullet) on a core that would idle. The batch is the same either way
  // (each environment steps alone; bookkeeping stays in env order).
  void set_two_lanes(bool on);

  // Also save each environment's exact state once per rollout, before a step
  // drawn among those whose `horizon` actions lie in the rollout
  // (rollout/sim_state_draw.h): the quantifier replays (s, a) pairs from there.
  // The states leave the random stream out (sim::Env::RandomStream::kOmit).
  void set_record_sim_states(bool on, int horizon = 1) {
    record_sim_states_ = on;
    sim_state_horizon_ = horizon < 1 ? 1 : horizon;  // A state needs at least the action taken from it.
  }

  const sim::TaskSpec& spec() const { return envs_.front()->spec(); }
  const CollectTiming& timing() const { return timing_; }
  int num_envs() const { return static_cast<int>(envs_.size()); }

  // Everything needed to continue exactly: env states, running returns, counters.
  void Save(proto::Checkpoint* checkpoint) const;
  void Restore(const proto::Checkpoint& checkpoint);

 private:
  // The actions to record for a step's observations; filling `drive` steps
  // the envs with those instead.
  using ActFn = std::function<nn::ActResult(const Eigen::Ref<const Eigen::MatrixXf>& obs, Eigen::MatrixXf* drive)>;
  RolloutBatch CollectWith(int steps, EpisodeStats* stats, const ActFn& act_on);
  void ResetEnv(int e);
  // fn(e) for every environment: on two lanes when set_two_lanes.
  void ForEachEnv(const std::function<void(int e)>& fn);
  std::vector<std::unique_ptr<sim::Env>> envs_;
  std::vector<double> running_return_;
  std::vector<uint64_t> episodes_;
  uint64_t seed_;
  bool record_sim_states_ = false;
  int sim_state_horizon_ = 1;
  std::unique_ptr<WorkerThread> lane_;  // set_two_lanes: the first half's thread.
  CollectTiming timing_;
};

}  // namespace pse::rollout
