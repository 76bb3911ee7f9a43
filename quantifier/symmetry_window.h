// D where the policy goes: measures (s, a) samples taken from rollouts against
// their transformed twins (rollout/symmetry_estimator.h) for every
// non-identity element of the config's group, keeps the newest
// `symmetry.window` samples' values per element (with D_eq3, the reward gap ε
// and, if asked, δ, pooled over the elements), and summarizes them as a SymmetryEstimate with λ at a learner
// iteration. The quantifier service feeds it from the trajectory stream
// (quantifier_loop.h), `pse train` from its own rollouts
// (train/symmetry_source.h): both follow the same D. Thread-compatible.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "proto/config.pb.h"
#include "proto/sim_state.pb.h"
#include "proto/symmetry.pb.h"
#include "proto/trajectory.pb.h"
#include "rollout/rollout.h"
#include "rollout/symmetry_estimator.h"
#include "symmetry/group.h"

namespace pse::quantifier {

// One (s, a) pair: an environment's exact state and the `horizon` joint
// actions (agents × action dim each) taken from it.
struct SymmetrySample {
  proto::SimStateData state;
  std::vector<Eigen::MatrixXf> actions;
};

// Why a trajectory chunk gave no sample.
enum class SampleRejection {
  kNone,
  kNoState,   // It carries no saved state (not an error: actors may not record one).
  kBadState,  // Its saved state does not parse, or its sizes do not add up.
  kTooShort,  // Fewer than `horizon` actions from its saved state's step on, and no episode end among them.
};
const char* RejectionName(SampleRejection r);  // "bad_state", …

// The sample a chunk carries: its saved state (before step `step`, drawn by
// the actor; rollout/sim_state_draw.h) and the `horizon` joint actions from
// that step on, cut after a step that ends the episode (the rollout goes on
// in the next one; the paired rollout replays the actions of one episode, and
// a cut sample's D spans fewer than H steps: only with H > 1, where episodes
// end inside a rollout).
SampleRejection SampleOfChunk(const proto::TrajectoryChunk& chunk, int horizon, SymmetrySample* out);

// Environment `env` of a batch collected with simulator states recorded
// (RolloutCollector::set_record_sim_states), the same sample, cut at the
// episode's end alike. Throws
// pse::Error if the batch has no states or fewer than `horizon` actions from
// the state's step on.
SymmetrySample SampleOfBatch(const rollout::RolloutBatch& batch, int env, int horizon);

class SymmetryWindow {
 public:
  // The config's task, level, group, horizon, D definition, window, schedule
  // and seed. `measure_delta`: also δ (4 draws per side, for the
  // Proposition-1 bound) when the level is above 0; it costs 8 rollouts per
  // element and sample, and λ does not depend on it.
  SymmetryWindow(const proto::ExperimentConfig& config, bool measure_delta);

  // Measures `sample` against every element and pushes the values. Throws
  // pse::Error if the simulator cannot replay it; nothing is pushed then.
  void Measure(const SymmetrySample& sample);

  bool empty() const { return measured_ == 0; }
  uint64_t measured() const { return measured_; }  // Samples, in all.
  // Whether its D may be used: it holds symmetry.min_samples (at least one).
  // pse up's quantifier publishes nothing before, pse train keeps fallback_d.
  bool ready() const { return measured_ >= min_samples_; }
  uint64_t min_samples() const { return min_samples_; }
  double D() const;                       // Over the window and every element.
  std::vector<double> DPerElement() const;  // NonIdentityElements order.
  // Everything the quantifier publishes, λ at learner iteration k (run id,
  // definition, per-element D and λ, D_eq3, ε, δ, bound, regime); not the time.
  proto::SymmetryEstimate Estimate(uint64_t k) const;

  // Everything the window holds (values, counts, its random stream) as text,
  // and back: a resumed pse train reads the same D. Restore throws pse::Error
  // on text that is not a window of this config's group.
  std::string SaveState() const;
  void RestoreState(const std::string& text);

  const std::vector<symmetry::GroupElement>& elements() const { return elements_; }
  const rollout::QuantifyOptions& options() const { return options_; }
  size_t window_size() const { return window_; }  // Values kept per element.
  const std::string& task_name() const { return pair_.spec().name; }

 private:
  size_t pooled_capacity() const { return window_ * elements_.size(); }  // D_eq3's, ε's and δ's.

  proto::ExperimentConfig config_;
  rollout::QuantifyOptions options_;
  rollout::PairedRollout pair_;
  std::vector<symmetry::GroupElement> elements_;
  bool measure_delta_;
  size_t window_;
  uint64_t min_samples_;
  std::vector<std::deque<double>> d_;  // Per element.
  std::deque<double> d_eq3_, gaps_, deltas_;  // Every element's, pooled: window_ samples' worth.
  std::mt19937_64 rng_;
  uint64_t measured_ = 0;
};

}  // namespace pse::quantifier
