// The quantifier's work, without any transport: take (s, a) samples from the
// trajectory chunks a source delivers (each chunk carries its environment's
// state before one drawn step, SavedSimState.step), measure them in a SymmetryWindow at a bounded rate,
// follow the learner's iteration k from its weights (through the actors'
// WeightsGate), and hand an estimate with λ at k to a sink every
// symmetry.publish_period_s. The DDS service (quantifier_service.cc) plugs bus
// endpoints into the interfaces and maps the stats to Prometheus; tests plug
// fakes and move the clock by hand. Not thread-safe: one thread runs the loop.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>

#include "proto/config.pb.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "quantifier/symmetry_window.h"
#include "rollout/weights_gate.h"

namespace pse::quantifier {

class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // Calls `each` on up to `max` chunks that arrived since the last call; never blocks.
  virtual void Poll(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) = 0;
};

class EstimateSink {
 public:
  virtual ~EstimateSink() = default;
  // False if the estimate could not be delivered (counted; the loop goes on).
  virtual bool Publish(const proto::SymmetryEstimate& estimate) = 0;
};

struct QuantifierOptions {
  proto::ExperimentConfig config;
  // Called once per refused weights snapshot with the reason and a detail
  // (the service counts them in pse_bus_dropped_total{topic="pse_weights"}).
  std::function<void(const std::string& reason, const std::string& detail)> on_weights_refused;
  // The loop's clock (sampling rate, publish period); tests pass one they move by hand.
  std::function<std::chrono::steady_clock::time_point()> now = [] { return std::chrono::steady_clock::now(); };
};

struct QuantifierStats {
  uint64_t samples = 0;            // Measured.
  uint64_t chunks_bad_state = 0;   // Chunks whose saved state did not parse (or sizes did not add up).
  uint64_t chunks_no_state = 0;    // Chunks with no saved state (actors that record none).
  uint64_t chunks_too_short = 0;   // Fewer than the horizon's actions after their state, no episode end among them.
  uint64_t chunks_other_config = 0;  // Chunks of another task or level than this quantifier's config.
  uint64_t replay_failed = 0;      // Samples the simulator could not replay.
  uint64_t samples_skipped = 0;    // Pending samples pushed out by newer ones.
  uint64_t published = 0;
  uint64_t publish_failed = 0;
  uint64_t learner_iteration = 0;  // k that λ follows.
  std::string first_replay_error;  // For one warning.
};

class QuantifierLoop {
 public:
  // Not owned; none may be null.
  QuantifierLoop(QuantifierOptions options, ChunkSource* chunks, rollout::WeightsSource* weights, EstimateSink* sink);

  // Takes what arrived, measures the samples that are due, and publishes if
  // the period is up and anything was measured. Returns true if it measured
  // a sample (call again at once), false otherwise (wait a little first).
  bool RunOnce();

  const QuantifierStats& stats() const { return stats_; }
  const SymmetryWindow& window() const { return window_; }
  // The newest estimate handed to the sink (empty before the first).
  const proto::SymmetryEstimate& last_estimate() const { return last_; }
  double samples_per_second() const { return samples_per_s_; }

  // Pending samples kept; older ones make way (the stream must never back up).
  static constexpr size_t kPending = 16;

 private:
  using Clock = std::chrono::steady_clock;
  void TakeChunks();
  void FollowLearner();
  bool MeasureDue(Clock::time_point now);
  void PublishIfDue(Clock::time_point now);

  QuantifierOptions options_;
  ChunkSource* chunks_;
  rollout::WeightsSource* weights_;
  EstimateSink* sink_;
  SymmetryWindow window_;
  rollout::WeightsGate gate_;
  std::deque<SymmetrySample> pending_;
  double samples_per_s_;
  Clock::duration sample_interval_, publish_period_;
  Clock::time_point next_sample_, next_publish_;
  proto::SymmetryEstimate last_;
  QuantifierStats stats_;
};

}  // namespace pse::quantifier
