// Where the learner gets the symmetry degree D: a fixed value, an estimate
// made in this process with the quantifier's estimator, or (later) the
// quantifier service over DDS. Not thread-safe.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "proto/config.pb.h"

namespace pse::train {

class SymmetrySource {
 public:
  virtual ~SymmetrySource() = default;
  virtual double D() = 0;
  // D per non-identity element (NonIdentityElements order); empty if unknown.
  virtual std::vector<double> DPerElement() { return {}; }
  virtual std::string Describe() const = 0;
};

// Always the same D (the config's fallback_d, or a value from the command line).
std::unique_ptr<SymmetrySource> FixedSymmetry(double d);

// Estimates D once, in process, with paired rollouts of the run's task and
// level (`samples` states × every non-identity element of the config's
// group), then keeps it and its value per element.
std::unique_ptr<SymmetrySource> EstimatedSymmetry(const proto::ExperimentConfig& config, int samples);

}  // namespace pse::train
