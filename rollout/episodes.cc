#include "rollout/episodes.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "rollout/sim_state_draw.h"
#include "sim/make_env.h"

namespace pse::rollout {
namespace {

void Append(google::protobuf::RepeatedField<float>* out, const float* begin, long n) { out->Add(begin, begin + n); }

// Rows of `m` as one row-major run of floats.
void AppendRows(google::protobuf::RepeatedField<float>* out, const Eigen::MatrixXf& m) {
  const nn::RowMatrix r = m;
  Append(out, r.data(), r.size());
}

}  // namespace

Eigen::MatrixXf ExploringActions(const sim::TaskSpec& spec, const Eigen::MatrixXf& out, const Exploration& x,
                                 std::mt19937_64& rng) {
  const int n = static_cast<int>(out.rows());
  const int num_actions = spec.action.num_actions;
  Eigen::MatrixXf a(n, spec.action.dim);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  switch (x.kind) {
    case Exploration::Kind::kEpsilonGreedy: {
      if (num_actions == 0) throw Error("rollout: ε-greedy needs discrete actions");
      std::uniform_int_distribution<int> pick(0, num_actions - 1);
      for (int i = 0; i < n; ++i) {
        int best = 0;
        out.row(i).maxCoeff(&best);
        a(i, 0) = static_cast<float>(u01(rng) < x.epsilon ? pick(rng) : best);
      }
      return a;
    }
    case Exploration::Kind::kGaussianNoise: {
      if (num_actions != 0) throw Error("rollout: Gaussian exploration needs continuous actions");
      std::normal_distribution<double> noise(0.0, x.noise_std);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < spec.action.dim; ++j) a(i, j) = static_cast<float>(std::clamp(out(i, j) + noise(rng), -1.0, 1.0));
      return a;
    }
    case Exploration::Kind::kUniform:
    case Exploration::Kind::kSample:
      break;
  }
  throw Error("rollout: ExploringActions handles ε-greedy and Gaussian noise only");
}

EpisodeCollector::EpisodeCollector(proto::Task task, const sim::EnvOptions& options, int num_envs, uint64_t seed)
    : seed_(seed) {
  if (num_envs < 1) throw Error("episodes: needs at least one environment");
  auto shared_task = sim::MakeTask(task, options);
  for (int e = 0; e < num_envs; ++e) envs_.push_back(std::make_unique<sim::Env>(shared_task, options));
  episodes_.assign(static_cast<size_t>(num_envs), 0);
}

uint64_t EpisodeCollector::episodes() const {
  uint64_t total = 0;
  for (uint64_t n : episodes_) total += n;
  return total;
}

std::vector<proto::TrajectoryChunk> EpisodeCollector::Collect(const nn::Policy* policy, const Exploration& x,
                                                              std::mt19937_64& rng, EpisodeStats* stats) {
  if (x.kind != Exploration::Kind::kUniform && policy == nullptr) throw Error("episodes: exploration needs a policy");
  const sim::TaskSpec& s = spec();
  const int E = num_envs(), N = s.num_agents;
  std::vector<proto::TrajectoryChunk> chunks(static_cast<size_t>(E));
  std::vector<double> returns(static_cast<size_t>(E), 0.0);
  std::vector<bool> running(static_cast<size_t>(E), true);
  for (int e = 0; e < E; ++e) {
    // seed + env index for the first episode (STYLE.md §7), then a fresh seed per episode.
    const uint64_t n = episodes_[static_cast<size_t>(e)]++;
    envs_[static_cast<size_t>(e)]->Reset(seed_ + static_cast<uint64_t>(e) + n * 1000003u);
    proto::TrajectoryChunk& c = chunks[static_cast<size_t>(e)];
    c.set_task(s.task);
    c.set_env_index(static_cast<uint32_t>(e));
    c.set_num_agents(static_cast<uint32_t>(N));
    c.set_state_dim(static_cast<uint32_t>(s.state_dim));
    c.set_obs_dim(static_cast<uint32_t>(s.obs_dim));
    c.set_action_dim(static_cast<uint32_t>(s.action.dim));
  }
  Eigen::MatrixXf obs, actions;
  Eigen::VectorXf state;
  for (int live = E; live > 0;) {
    for (int e = 0; e < E; ++e) {
      if (!running[static_cast<size_t>(e)]) continue;
      sim::Env& env = *envs_[static_cast<size_t>(e)];
      proto::TrajectoryChunk& c = chunks[static_cast<size_t>(e)];
      const int t = static_cast<int>(c.num_steps());
      const uint64_t episode = episodes_[static_cast<size_t>(e)] - 1;  // This Collect's, counted above.
      if (record_sim_states_ && KeepSimStateAt(seed_, e, episode, t)) {
        proto::SavedSimState* saved = c.sim_states_size() == 0 ? c.add_sim_states() : c.mutable_sim_states(0);
        saved->set_step(static_cast<uint32_t>(t));
        saved->set_data(env.Save(sim::Env::RandomStream::kOmit).SerializeAsString());
      }
      env.Observe(&obs);
      env.State(&state);
      AppendRows(c.mutable_observations(), obs);
      Append(c.mutable_states(), state.data(), state.size());
      if (x.kind == Exploration::Kind::kUniform) {
        actions = env.RandomActions(rng);
      } else if (x.kind == Exploration::Kind::kSample) {
        actions = policy->Act(obs, rng).actions;
      } else {
        actions = ExploringActions(s, policy->Forward(obs), x, rng);
      }
      AppendRows(c.mutable_actions(), actions);
      const sim::StepResult r = env.Step(actions);
      Append(c.mutable_rewards(), r.rewards.data(), N);
      c.add_team_rewards(static_cast<float>(r.info.team_reward));
      c.add_dones(r.done);
      c.set_num_steps(c.num_steps() + 1);
      returns[static_cast<size_t>(e)] += r.info.team_reward;
      stats->collisions += r.info.collisions;
      stats->risky_pairs += r.info.risky_pairs;
      ++stats->steps;
      if (!r.done) continue;
      env.Observe(&obs);
      env.State(&state);
      AppendRows(c.mutable_next_observations(), obs);
      Append(c.mutable_next_state(), state.data(), state.size());
      c.set_terminal(r.terminal);
      c.add_episode_returns(static_cast<float>(returns[static_cast<size_t>(e)]));
      stats->returns.push_back(returns[static_cast<size_t>(e)]);
      stats->success.push_back(r.info.success ? 1.0 : 0.0);
      running[static_cast<size_t>(e)] = false;
      --live;
    }
  }
  return chunks;
}

void EpisodeCollector::Save(proto::Checkpoint* checkpoint) const {
  auto* rollout = checkpoint->mutable_rollout();
  rollout->Clear();
  for (uint64_t n : episodes_) rollout->add_episodes(n);
}

void EpisodeCollector::Restore(const proto::Checkpoint& checkpoint) {
  const auto& rollout = checkpoint.rollout();
  if (rollout.episodes_size() != num_envs()) {
    throw Error("checkpoint: has " + std::to_string(rollout.episodes_size()) + " environments, the run has " +
                std::to_string(num_envs()));
  }
  for (int e = 0; e < num_envs(); ++e) episodes_[static_cast<size_t>(e)] = rollout.episodes(e);
}

}  // namespace pse::rollout
