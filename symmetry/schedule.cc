#include "symmetry/schedule.h"

#include <cmath>

namespace pse::symmetry {

ScheduleParams ScheduleFromConfig(const proto::ExperimentConfig& config) {
  ScheduleParams p;
  p.variant = config.variant();
  p.beta_augment = config.symmetry().beta_augment();
  p.beta_loss = config.symmetry().beta_loss();
  p.d_threshold = config.symmetry().d_threshold();
  p.se_coefficient = config.symmetry().se_coefficient();
  return p;
}

Lambdas ComputeLambdas(const ScheduleParams& p, double d, uint64_t k) {
  Lambdas out;
  out.partial_symmetry = d >= p.d_threshold;
  switch (p.variant) {
    case proto::SE:
      out.augment = out.loss = p.se_coefficient;
      break;
    case proto::PSE:
      if (out.partial_symmetry) {
        out.augment = d * std::exp(-p.beta_augment * static_cast<double>(k));
        out.loss = d * std::exp(-p.beta_loss * static_cast<double>(k));
      }
      break;
    default:  // baseline
      break;
  }
  return out;
}

}  // namespace pse::symmetry
