// The PSE coefficients (paper Eq. 4): λ(D, k) = D·e^{−βk}, with the regime
// cut-off and the ablation variants. Pure functions; thread-safe.
#pragma once

#include <cstdint>

#include "proto/common.pb.h"
#include "proto/config.pb.h"

namespace pse::symmetry {

struct ScheduleParams {
  proto::Variant variant = proto::PSE;
  double beta_augment = 0.001;   // β1.
  double beta_loss = 0.0005;     // β2.
  double d_threshold = 0.6;      // D below: regime C2 (no symmetry), λ = 0.
  double se_coefficient = 0.5;   // The `se` variant's fixed λ1 = λ2.
};

struct Lambdas {
  double augment = 0;  // λ1: probability of augmenting this iteration.
  double loss = 0;     // λ2: weight of the consistency loss.
  bool partial_symmetry = true;  // Regime C1 (false: C2).
};

// The schedule of a run: its variant and symmetry settings.
ScheduleParams ScheduleFromConfig(const proto::ExperimentConfig& config);

// λ for symmetry degree `d` at learner iteration `k`.
//   baseline: 0, 0.   se: the fixed coefficient, D ignored.
//   pse: D·exp(−β1·k), D·exp(−β2·k); both 0 when D < threshold.
Lambdas ComputeLambdas(const ScheduleParams& params, double d, uint64_t k);

}  // namespace pse::symmetry
