#include "learner/pse/element_draw.h"

#include "core/error.h"

namespace pse::learner {

SymmetryDraw DrawSymmetry(const std::vector<symmetry::GroupElement>& elements, const symmetry::Lambdas& lambdas,
                          std::mt19937_64& rng, int forced_element) {
  if (elements.empty()) throw Error("learner: no group elements to draw from");
  SymmetryDraw d;
  const double r = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  d.element = static_cast<size_t>(rng() % elements.size());
  if (forced_element != 0) d.element = static_cast<size_t>(forced_element - 1);
  if (d.element >= elements.size()) throw Error("learner: forced group element out of range");
  d.augment = forced_element != 0 || r < lambdas.AugmentFor(d.element);
  d.loss_weight = lambdas.LossFor(d.element);
  return d;
}

std::vector<symmetry::GroupElement> LearnerElements(const proto::ExperimentConfig& config) {
  return symmetry::NonIdentityElements(
      config.variant() == proto::PSE && config.symmetry().group() == proto::SymmetryConfig::D4, 1);
}

}  // namespace pse::learner
