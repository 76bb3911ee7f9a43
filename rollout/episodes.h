// Whole episodes for off-policy learners (QMIX, MADDPG): a vector of
// environments stepped in lock step until each has finished one episode,
// every episode returned as one TrajectoryChunk with its final observations,
// team rewards and terminal flag (proto/trajectory.proto), ready for a replay
// table. How actions are chosen from the Eigen network's outputs is the
// learner's exploration rule. Thread-compatible.
//
//   EpisodeCollector c(proto::NAVIGATION, env_options, 8, seed);
//   auto episodes = c.Collect(&policy, Exploration::EpsilonGreedy(0.3), rng, &stats);
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "nn/eigen_policy.h"
#include "proto/checkpoint.pb.h"
#include "proto/trajectory.pb.h"
#include "rollout/episode_check.h"
#include "rollout/rollout.h"
#include "sim/env.h"

namespace pse::rollout {

struct Exploration {
  enum class Kind {
    kUniform,        // Uniformly random actions (warm-up episodes; no policy needed).
    kSample,         // Sample the policy's distribution (Gumbel-softmax actors act like this).
    kEpsilonGreedy,  // Outputs are Q-values: argmax, or with probability ε a uniform action.
    kGaussianNoise,  // Outputs are actions: add N(0, σ²) per component, clip to [−1, 1].
  };
  Kind kind = Kind::kSample;
  double epsilon = 0;    // kEpsilonGreedy.
  double noise_std = 0;  // kGaussianNoise.

  static Exploration Uniform() { return {Kind::kUniform, 0, 0}; }
  static Exploration EpsilonGreedy(double epsilon) { return {Kind::kEpsilonGreedy, epsilon, 0}; }
  static Exploration GaussianNoise(double std) { return {Kind::kGaussianNoise, 0, std}; }
};

// Joint actions (rows: agents) for network outputs `out` (rows: agents) under
// `exploration`; `spec` gives the action kind and count.
Eigen::MatrixXf ExploringActions(const sim::TaskSpec& spec, const Eigen::MatrixXf& out, const Exploration& exploration,
                                 std::mt19937_64& rng);

class EpisodeCollector {
 public:
  EpisodeCollector(proto::Task task, const sim::EnvOptions& options, int num_envs, uint64_t seed);

  // One new episode per environment. `policy` may be null for kUniform.
  std::vector<proto::TrajectoryChunk> Collect(const nn::Policy* policy, const Exploration& exploration,
                                              std::mt19937_64& rng, EpisodeStats* stats);

  // Also save each environment's exact state before one step of its episode,
  // every step equally likely (rollout/sim_state_draw.h): the quantifier
  // replays (s, a) pairs from the trajectory stream there. The states leave
  // the random stream out (sim::Env::RandomStream::kOmit): a pair reseeds it.
  void set_record_sim_states(bool on) { record_sim_states_ = on; }

  const sim::TaskSpec& spec() const { return envs_.front()->spec(); }
  int num_envs() const { return static_cast<int>(envs_.size()); }
  uint64_t episodes() const;  // Collected so far, over all environments.

  // Episodes start fresh on every Collect, so the episode counters (which
  // seed the next episodes) are all there is to save.
  void Save(proto::Checkpoint* checkpoint) const;
  void Restore(const proto::Checkpoint& checkpoint);

 private:
  std::vector<std::unique_ptr<sim::Env>> envs_;
  std::vector<uint64_t> episodes_;
  uint64_t seed_;
  bool record_sim_states_ = false;
};

}  // namespace pse::rollout
