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
  p.per_element = config.symmetry().per_element_lambda();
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

Lambdas ComputeElementLambdas(const ScheduleParams& p, double d_all, const std::vector<double>& d_per_element,
                              uint64_t k) {
  if (!p.per_element || d_per_element.empty()) return ComputeLambdas(p, d_all, k);
  Lambdas out;
  out.partial_symmetry = false;
  for (double d : d_per_element) {
    const Lambdas e = ComputeLambdas(p, d, k);
    out.element_augment.push_back(e.augment);
    out.element_loss.push_back(e.loss);
    out.augment += e.augment / static_cast<double>(d_per_element.size());
    out.loss += e.loss / static_cast<double>(d_per_element.size());
    out.partial_symmetry = out.partial_symmetry || e.partial_symmetry;
  }
  return out;
}

}  // namespace pse::symmetry
