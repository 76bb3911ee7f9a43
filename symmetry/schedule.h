// The PSE coefficients (paper Eq. 4): λ(D, k) = D·e^{−βk}, with the regime
// cut-off and the ablation variants. Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "proto/common.pb.h"
#include "proto/config.pb.h"

namespace pse::symmetry {

struct ScheduleParams {
  proto::Variant variant = proto::PSE;
  double beta_augment = 0.001;   // β1.
  double beta_loss = 0.0005;     // β2.
  double d_threshold = 0.85;     // D below: regime C2 (no symmetry), λ = 0.
  double se_coefficient = 0.5;   // The `se` variant's fixed λ1 = λ2.
  bool per_element = false;      // λ_g from each element's own D_g (symmetry.per_element_lambda).
};

struct Lambdas {
  double augment = 0;  // λ1: probability of augmenting this iteration.
  double loss = 0;     // λ2: weight of the consistency loss.
  bool partial_symmetry = true;  // Regime C1 (false: C2).
  // Per non-identity group element, in NonIdentityElements order, when λ is
  // computed per element; empty: every element takes `augment` and `loss`.
  // With them, `augment` and `loss` are the means over the elements.
  std::vector<double> element_augment, element_loss;

  // One λ pair for every element, regime C1.
  static Lambdas Same(double augment, double loss) {
    Lambdas l;
    l.augment = augment;
    l.loss = loss;
    return l;
  }

  double AugmentFor(size_t element) const { return element_augment.empty() ? augment : element_augment.at(element); }
  double LossFor(size_t element) const { return element_loss.empty() ? loss : element_loss.at(element); }
};

// The schedule of a run: its variant and symmetry settings.
ScheduleParams ScheduleFromConfig(const proto::ExperimentConfig& config);

// λ for symmetry degree `d` at learner iteration `k`.
//   baseline: 0, 0.   se: the fixed coefficient, D ignored.
//   pse: D·exp(−β1·k), D·exp(−β2·k); both 0 when D < threshold.
Lambdas ComputeLambdas(const ScheduleParams& params, double d, uint64_t k);

// λ_g for each element from its own D_g: the rule above per element, so an
// element whose D_g is below the threshold is never used while the others
// are. partial_symmetry: some element is in C1. With params.per_element off,
// or no per-element D, this is ComputeLambdas of `d_all`.
Lambdas ComputeElementLambdas(const ScheduleParams& params, double d_all, const std::vector<double>& d_per_element,
                              uint64_t k);

}  // namespace pse::symmetry
