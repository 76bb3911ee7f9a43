// Where pse train's learner gets the symmetry degree D: a fixed value, an
// estimate made once before training, or one that follows the policy's own
// rollouts through the quantifier service's window (pse up's D, in process).
// Not thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "proto/checkpoint.pb.h"
#include "proto/config.pb.h"
#include "rollout/rollout.h"

namespace pse::train {

class SymmetrySource {
 public:
  virtual ~SymmetrySource() = default;
  virtual double D() = 0;
  // D per non-identity element (NonIdentityElements order); empty if unknown.
  virtual std::vector<double> DPerElement() { return {}; }
  virtual std::string Describe() const = 0;
  // A source that follows the policy sees each iteration's rollout, collected
  // with simulator states recorded (RolloutCollector::set_record_sim_states).
  virtual bool wants_rollouts() const { return false; }
  virtual void Observe(const rollout::RolloutBatch&) {}
  // What a resumed run needs to read the same D (into the checkpoint's
  // rollout state, after the collector's). Restore returns false if the
  // checkpoint carries none for a source that keeps one.
  virtual void Save(proto::Checkpoint*) const {}
  virtual bool Restore(const proto::Checkpoint&) { return true; }
};

// Always the same D (the config's fallback_d, or a value from the command line).
std::unique_ptr<SymmetrySource> FixedSymmetry(double d);

// Estimates D once, in process, with paired rollouts of the run's task and
// level (`samples` states × every non-identity element of the config's
// group), then keeps it and its value per element.
std::unique_ptr<SymmetrySource> EstimatedSymmetry(const proto::ExperimentConfig& config, int samples);

// D where the policy goes, as the quantifier service follows it: each
// rollout's recorded states (one per environment, at a drawn step),
// symmetry.train_samples_per_iteration of them (the environments in turn),
// measured into a quantifier::SymmetryWindow; the
// config's fallback_d until it holds symmetry.min_samples (as the quantifier
// publishes nothing before). δ is not measured (λ does not use it).
std::unique_ptr<SymmetrySource> OnlineSymmetry(const proto::ExperimentConfig& config);

// What pse train uses for a config: `fixed_d` if set, else for PSE the online
// source (or, with train_samples_per_iteration 0 or an off-policy learner,
// one estimate from `estimate_samples` random-policy states), else fallback_d.
std::unique_ptr<SymmetrySource> SymmetryFor(const proto::ExperimentConfig& config, std::optional<double> fixed_d,
                                            int estimate_samples);

}  // namespace pse::train
