// The actor's work, without any transport: step environments with the newest
// Eigen policy, cut the experience into one trajectory chunk per environment
// (off-policy learners: one whole episode per environment, explored as the
// weights say — ε-greedy for QMIX, sampling for MADDPG) and hand the chunks
// to a sink. New weights are swapped in between rounds. An on-policy actor
// with a CreditLink steps a round only when the replay's credit allows one
// (replay/actor_credit.h), so it never runs ahead of the learner; without
// one, max_rounds_per_version paces it. The DDS service plugs bus endpoints
// into the interfaces; tests plug fakes. Not thread-safe: one thread runs the loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "rollout/weights_gate.h"
#include "nn/eigen_policy.h"
#include "rollout/chunks.h"
#include "rollout/episodes.h"
#include "rollout/rollout.h"
#include "proto/config.pb.h"
#include "proto/trajectory.pb.h"
#include "proto/weights.pb.h"

namespace pse::actor {

class ChunkSink {
 public:
  virtual ~ChunkSink() = default;
  // False if the chunk could not be delivered (counted; the actor goes on).
  virtual bool Send(const proto::TrajectoryChunk& chunk) = 0;
};

using rollout::WeightsSource;  // rollout/weights_gate.h: the quantifier polls weights too.

// The actor's side of the replay's flow control.
class CreditLink {
 public:
  virtual ~CreditLink() = default;
  // Rounds this actor may have stepped in all, from the newest grant that
  // names it; nullopt before one does. Never blocks.
  virtual std::optional<uint64_t> RoundsAllowed() = 0;
  // The learners' newest version as the replay judges staleness by, from
  // the newest grant; nullopt before one. Never blocks.
  virtual std::optional<uint64_t> LearnerVersion() = 0;
  // Tells the replay this actor exists, how far it is and what a round is.
  virtual void Report(uint64_t rounds_done, uint32_t round_steps) = 0;
};

struct ActorOptions {
  std::string run_id = "local";
  std::string actor_id = "actor-0";
  uint64_t incarnation = 0;  // Random per process start (the service draws it); stamped on every chunk.
  proto::Task task = proto::FORMATION_CHANGE;
  sim::EnvOptions env;  // Its level is the one each chunk is stamped with.
  int num_envs = 8;
  bool two_lanes = false;  // On-policy: step the environments on two threads (services.actor_lanes).
  int chunk_steps = 25;  // Steps per chunk (the learner's rollout length).
  bool whole_episodes = false;  // Off-policy learners: each chunk is one whole episode (chunk_steps unused).
  uint64_t seed = 1;     // Environments get seed + index; actions their own stream.
  // Each chunk carries its environment's simulator state before one step,
  // drawn among those with `sim_state_horizon` actions after it in the chunk
  // (the quantifier's paired rollouts; rollout/sim_state_draw.h).
  bool record_sim_states = true;
  int sim_state_horizon = 1;
  // Under credit: weights more than this many versions behind the learner's
  // make steps the replay drops as stale; the actor waits for newer ones.
  uint32_t max_policy_lag = 4;
  int max_rounds_per_version = 2;  // Then wait for newer weights (0 = never wait)…
  double stalled_round_period_s = 0.5;  // …but while none come (a learner restarting), still step one round this often.
  rollout::WeightsGateOptions weights_gate;  // Which snapshots it adopts (rollout/weights_gate.h).
  // Called once per refused snapshot with the reason and a detail (the
  // service counts them in pse_bus_dropped_total{topic="pse_weights"}).
  std::function<void(const std::string& reason, const std::string& detail)> on_weights_refused;
  // The loop's clock (pacing, waits, reports); tests pass one they move by hand.
  std::function<std::chrono::steady_clock::time_point()> now = [] { return std::chrono::steady_clock::now(); };
};

// What a run's config sets: the task and its environments, chunking, pacing
// and the weights gate. The caller names the actor and gives it its seed.
ActorOptions ActorOptionsFromConfig(const proto::ExperimentConfig& config);

struct ActorStats {
  uint64_t env_steps = 0;
  uint64_t chunks_sent = 0;
  uint64_t chunks_failed = 0;  // Refused by the stream, or not tried after a refusal in the same round.
  uint64_t episodes = 0;
  double last_mean_return = 0;  // Over the episodes that ended in the last round.
  double return_sum = 0;        // Of every episode that ended: a reader windows the fleet's returns by
                                // differences of (episodes, return_sum), as pse up's status does.
  uint64_t rounds = 0;          // Stepped and sent.
  double wait_credit_seconds = 0;   // Idle with a policy, waiting for the replay's credit.
  double wait_weights_seconds = 0;  // Idle waiting for (newer) weights.
  uint64_t policy_version = 0;  // In use.
  uint64_t weights_rejected = 0;  // Snapshots that did not load (wrong task, corrupt).
  uint64_t weights_refused = 0;   // Snapshots the gate refused (another epoch, a version jump).
  uint64_t newest_version_seen = 0;  // Of the snapshots the gate did not refuse (the policy lag's reference).
};

class ActorLoop {
 public:
  // `credit` may be null (no flow control); not owned.
  ActorLoop(const ActorOptions& options, ChunkSink* sink, WeightsSource* weights, CreditLink* credit = nullptr);

  // Polls for weights, then, if a policy exists and credit (or the rounds per
  // version) allows, steps every environment chunk_steps times and sends one
  // chunk per environment. Returns false when nothing was stepped: no policy
  // yet, no credit, or the current version has had its rounds (call again
  // after a short wait; the time until then counts as waiting).
  bool RunRound();

  const ActorStats& stats() const { return stats_; }

 private:
  enum class Wait { kNone, kWeights, kCredit };
  void PollWeights();
  bool MayStep(std::chrono::steady_clock::time_point now, Wait* cause);
  void CountWait(std::chrono::steady_clock::time_point now);
  void ReportProgress(std::chrono::steady_clock::time_point now);  // To the credit link: rounds done, round size.
  int CollectRound(rollout::EpisodeStats* stats);  // Sends the round's chunks; returns its env steps.

  ActorOptions options_;
  ChunkSink* sink_;
  WeightsSource* weights_;
  CreditLink* credit_;
  std::unique_ptr<rollout::RolloutCollector> collector_;   // On-policy.
  std::unique_ptr<rollout::EpisodeCollector> episodes_;    // Whole episodes.
  std::optional<nn::EigenPolicy> policy_;
  rollout::WeightsGate gate_;
  rollout::Exploration exploration_;  // How the current weights explore.
  std::mt19937_64 rng_;
  uint64_t next_seq_ = 0;
  int rounds_on_version_ = 0;
  std::string last_rejection_;  // The cause of the weights last ignored, as logged.
  std::chrono::steady_clock::time_point last_round_{};
  std::chrono::steady_clock::time_point next_report_{};  // To the replay, while waiting for credit.
  Wait waiting_ = Wait::kNone;                           // Why the last call stepped nothing…
  std::chrono::steady_clock::time_point waiting_since_{};  // …and when it returned.
  ActorStats stats_;
};

}  // namespace pse::actor
