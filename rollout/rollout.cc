#include "rollout/rollout.h"

#include <chrono>
#include <string>

#include "core/error.h"
#include "rollout/sim_state_draw.h"
#include "sim/make_env.h"

namespace pse::rollout {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point from, Clock::time_point to) { return std::chrono::duration<double>(to - from).count(); }

}  // namespace

RolloutCollector::RolloutCollector(proto::Task task, const sim::EnvOptions& options, int num_envs, uint64_t seed)
    : seed_(seed) {
  if (num_envs < 1) throw Error("rollout: needs at least one environment");
  auto shared_task = sim::MakeTask(task, options);
  for (int e = 0; e < num_envs; ++e) envs_.push_back(std::make_unique<sim::Env>(shared_task, options));
  running_return_.assign(static_cast<size_t>(num_envs), 0.0);
  episodes_.assign(static_cast<size_t>(num_envs), 0);
  for (int e = 0; e < num_envs; ++e) ResetEnv(e);
}

void RolloutCollector::ResetEnv(int e) {
  // seed + env index for the first episode (STYLE.md §7), then a fresh seed per episode.
  const uint64_t n = episodes_[static_cast<size_t>(e)]++;
  envs_[static_cast<size_t>(e)]->Reset(seed_ + static_cast<uint64_t>(e) + n * 1000003u);
  running_return_[static_cast<size_t>(e)] = 0.0;
}

void RolloutCollector::set_two_lanes(bool on) {
  if (!on) {
    lane_.reset();
  } else if (!lane_) {
    lane_ = std::make_unique<WorkerThread>();
  }
}

void RolloutCollector::ForEachEnv(const std::function<void(int e)>& fn) {
  const int E = num_envs(), half = E / 2;
  if (!lane_ || half == 0) {
    for (int e = 0; e < E; ++e) fn(e);
    return;
  }
  RunSideBySide(
      lane_.get(), [&] { for (int e = 0; e < half; ++e) fn(e); }, [&] { for (int e = half; e < E; ++e) fn(e); });
}

RolloutBatch RolloutCollector::Collect(const nn::Policy& policy, int steps, std::mt19937_64& rng,
                                       EpisodeStats* stats) {
  return CollectWith(steps, stats,
                     [&](const Eigen::Ref<const Eigen::MatrixXf>& obs, Eigen::MatrixXf*) { return policy.Act(obs, rng); });
}

RolloutBatch RolloutCollector::CollectDemonstration(int steps, EpisodeStats* stats, const nn::Policy* driver) {
  std::mt19937_64 unused;  // The driver's mode draws nothing.
  return CollectWith(steps, stats, [&](const Eigen::Ref<const Eigen::MatrixXf>& obs, Eigen::MatrixXf* drive) {
    const int n = spec().num_agents;
    nn::ActResult act;
    act.actions.resize(obs.rows(), spec().action.dim);
    ForEachEnv([&](int e) { act.actions.middleRows(e * n, n) = envs_[static_cast<size_t>(e)]->DemonstrationActions(); });
    act.log_probs = Eigen::VectorXf::Zero(obs.rows());
    if (driver != nullptr) *drive = driver->Act(obs, unused, /*deterministic=*/true).actions;
    return act;
  });
}

RolloutBatch RolloutCollector::CollectWith(int steps, EpisodeStats* stats, const ActFn& act_on) {
  const sim::TaskSpec& s = spec();
  const int E = num_envs(), N = s.num_agents;
  RolloutBatch b;
  b.steps = steps;
  b.envs = E;
  b.agents = N;
  b.obs.resize(steps * E * N, s.obs_dim);
  b.states.resize(steps * E, s.state_dim);
  b.actions.resize(steps * E * N, s.action.dim);
  b.log_probs.resize(steps * E * N);
  b.rewards.resize(steps * E * N);
  b.dones.resize(steps * E);
  b.next_states.resize(E, s.state_dim);
  std::vector<int> record_at;  // Per env: the step whose state is saved.
  if (record_sim_states_) {
    b.sim_states.resize(static_cast<size_t>(E));
    for (int e = 0; e < E; ++e) {
      record_at.push_back(DrawSimStateStep(seed_, e, episodes_[static_cast<size_t>(e)],
                                           envs_[static_cast<size_t>(e)]->episode_step(), steps, sim_state_horizon_));
    }
  }
  Eigen::VectorXf state;
  std::vector<sim::StepResult> results(static_cast<size_t>(E));
  for (int t = 0; t < steps; ++t) {
    const Clock::time_point observe = Clock::now();
    ForEachEnv([&](int e) {
      sim::Env& env = *envs_[static_cast<size_t>(e)];
      if (!record_at.empty() && record_at[static_cast<size_t>(e)] == t) {
        b.sim_states[static_cast<size_t>(e)] = {t, env.Save(sim::Env::RandomStream::kOmit)};
      }
      thread_local Eigen::MatrixXf obs;  // Each lane's own, kept between steps.
      thread_local Eigen::VectorXf env_state;
      env.Observe(&obs);
      env.State(&env_state);
      b.obs.middleRows((t * E + e) * N, N) = obs;
      b.states.row(t * E + e) = env_state.transpose();
    });
    // One forward for all environments: per-call overhead dominates small
    // networks (LibTorch's above all). Rows are sampled in (env, agent)
    // order, the order one call per environment would take.
    const Clock::time_point act_start = Clock::now();
    Eigen::MatrixXf drive;  // Empty: the recorded actions step the envs.
    const nn::ActResult act = act_on(b.obs.middleRows(t * E * N, E * N), &drive);
    const Eigen::MatrixXf& stepped = drive.size() > 0 ? drive : act.actions;
    const Clock::time_point step_start = Clock::now();
    b.actions.middleRows(t * E * N, E * N) = act.actions;
    b.log_probs.segment(t * E * N, E * N) = act.log_probs;
    ForEachEnv([&](int e) { results[static_cast<size_t>(e)] = envs_[static_cast<size_t>(e)]->Step(stepped.middleRows(e * N, N)); });
    for (int e = 0; e < E; ++e) {  // In env order: the episodes' order in `stats`.
      const int row = (t * E + e) * N;
      const sim::StepResult& r = results[static_cast<size_t>(e)];
      b.rewards.segment(row, N) = r.rewards;
      b.dones(t * E + e) = r.done ? 1.f : 0.f;
      running_return_[static_cast<size_t>(e)] += r.info.team_reward;
      stats->collisions += r.info.collisions;
      stats->risky_pairs += r.info.risky_pairs;
      ++stats->steps;
      if (r.done) {
        stats->returns.push_back(running_return_[static_cast<size_t>(e)]);
        stats->success.push_back(r.info.success ? 1.0 : 0.0);
        ResetEnv(e);
      }
    }
    const Clock::time_point done = Clock::now();
    timing_.env_seconds += Seconds(observe, act_start) + Seconds(step_start, done);
    timing_.inference_seconds += Seconds(act_start, step_start);
  }
  for (int e = 0; e < E; ++e) {
    envs_[static_cast<size_t>(e)]->State(&state);
    b.next_states.row(e) = state.transpose();
  }
  return b;
}

void RolloutCollector::Save(proto::Checkpoint* checkpoint) const {
  auto* rollout = checkpoint->mutable_rollout();
  rollout->Clear();
  for (size_t e = 0; e < envs_.size(); ++e) {
    *rollout->add_env_states() = envs_[e]->Save();
    rollout->add_running_returns(running_return_[e]);
    rollout->add_episodes(episodes_[e]);
  }
}

void RolloutCollector::Restore(const proto::Checkpoint& checkpoint) {
  const auto& rollout = checkpoint.rollout();
  if (rollout.env_states_size() != num_envs()) {
    throw Error("checkpoint: has " + std::to_string(rollout.env_states_size()) + " environments, the run has " +
                std::to_string(num_envs()));
  }
  for (int e = 0; e < num_envs(); ++e) {
    envs_[static_cast<size_t>(e)]->Restore(rollout.env_states(e));
    running_return_[static_cast<size_t>(e)] = rollout.running_returns(e);
    episodes_[static_cast<size_t>(e)] = rollout.episodes(e);
  }
}

RolloutBatch SelectEnvs(const RolloutBatch& b, int first, int count) {
  if (first < 0 || count < 0 || first + count > b.envs) {
    throw Error("rollout: envs [" + std::to_string(first) + ", " + std::to_string(first + count) + ") are not in a batch of " +
                std::to_string(b.envs));
  }
  const int T = b.steps, E = b.envs, N = b.agents;
  RolloutBatch out;
  out.steps = T;
  out.envs = count;
  out.agents = N;
  out.oldest_policy_version = b.oldest_policy_version;
  out.obs.resize(int64_t{T} * count * N, b.obs.cols());
  out.actions.resize(int64_t{T} * count * N, b.actions.cols());
  out.log_probs.resize(int64_t{T} * count * N);
  out.rewards.resize(int64_t{T} * count * N);
  out.states.resize(int64_t{T} * count, b.states.cols());
  out.dones.resize(int64_t{T} * count);
  for (int t = 0; t < T; ++t) {
    const int64_t from = int64_t{t} * E + first, to = int64_t{t} * count;  // State rows; agent rows are ×N.
    out.states.middleRows(to, count) = b.states.middleRows(from, count);
    out.dones.segment(to, count) = b.dones.segment(from, count);
    out.obs.middleRows(to * N, count * N) = b.obs.middleRows(from * N, count * N);
    out.actions.middleRows(to * N, count * N) = b.actions.middleRows(from * N, count * N);
    out.log_probs.segment(to * N, count * N) = b.log_probs.segment(from * N, count * N);
    out.rewards.segment(to * N, count * N) = b.rewards.segment(from * N, count * N);
  }
  out.next_states = b.next_states.middleRows(first, count);
  if (!b.sim_states.empty()) out.sim_states.assign(b.sim_states.begin() + first, b.sim_states.begin() + first + count);
  return out;
}

}  // namespace pse::rollout
