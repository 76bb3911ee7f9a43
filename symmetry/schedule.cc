#include "symmetry/schedule.h"

#include <cmath>

namespace pse::symmetry {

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
