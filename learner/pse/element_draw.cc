#include "learner/pse/element_draw.h"

#include <algorithm>
#include <numeric>

#include "core/error.h"

namespace pse::learner {
namespace {

// Index of the element a uniform u ∈ [0, 1) falls on, by `weights` (positive somewhere).
size_t PickWeighted(const std::vector<double>& weights, double u) {
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  double below = 0;
  size_t last = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] <= 0) continue;
    below += weights[i];
    last = i;
    if (u * total < below) return i;
  }
  return last;  // u·total rounded up to the total.
}

}  // namespace

DrawParams DrawParamsFromConfig(const proto::ExperimentConfig& config) {
  DrawParams p;
  p.by_lambda = config.symmetry().element_draw() == proto::SymmetryConfig::BY_LAMBDA;
  p.copies = static_cast<int>(config.symmetry().copies());
  return p;
}

std::vector<SymmetryDraw> DrawSymmetries(const std::vector<symmetry::GroupElement>& elements,
                                         const symmetry::Lambdas& lambdas, const DrawParams& params,
                                         std::mt19937_64& rng, int forced_element) {
  if (elements.empty()) throw Error("learner: no group elements to draw from");
  const size_t n = elements.size();
  if (forced_element != 0) {
    if (forced_element < 0 || static_cast<size_t>(forced_element) > n) {
      throw Error("learner: forced group element out of range");
    }
    std::uniform_real_distribution<double>(0.0, 1.0)(rng);  // The stream moves as an ordinary draw's.
    rng();
    SymmetryDraw d;
    d.element = static_cast<size_t>(forced_element - 1);
    d.augment = true;
    d.loss_weight = lambdas.LossFor(d.element);
    return {d};
  }
  // Weights of the elements still to draw; 0 once drawn.
  std::vector<double> weights(n, 1.0);
  if (params.by_lambda) {
    bool any_augment = false;
    for (size_t i = 0; i < n; ++i) any_augment = any_augment || lambdas.AugmentFor(i) > 0;
    for (size_t i = 0; i < n; ++i) weights[i] = std::max(0.0, any_augment ? lambdas.AugmentFor(i) : lambdas.LossFor(i));
  }
  const size_t drawable = static_cast<size_t>(std::count_if(weights.begin(), weights.end(), [](double w) { return w > 0; }));
  const size_t copies = params.copies <= 0 ? drawable : std::min(drawable, static_cast<size_t>(params.copies));
  std::vector<SymmetryDraw> draws;
  for (size_t k = 0; k < copies; ++k) {
    SymmetryDraw d;
    const double r = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    if (params.by_lambda) {
      d.element = PickWeighted(weights, std::uniform_real_distribution<double>(0.0, 1.0)(rng));
    } else {
      // The k-th of the elements not drawn yet (k = 0: rng() % n, as one draw always was).
      size_t pick = static_cast<size_t>(rng() % (n - k));
      for (size_t i = 0; i < n; ++i) {
        if (weights[i] <= 0) continue;
        if (pick-- == 0) {
          d.element = i;
          break;
        }
      }
    }
    weights[d.element] = 0;
    d.augment = r < lambdas.AugmentFor(d.element);
    d.loss_weight = lambdas.LossFor(d.element);
    draws.push_back(d);
  }
  return draws;
}

SymmetryDraw DrawSymmetry(const std::vector<symmetry::GroupElement>& elements, const symmetry::Lambdas& lambdas,
                          const DrawParams& params, std::mt19937_64& rng, int forced_element) {
  DrawParams one = params;
  one.copies = 1;
  const std::vector<SymmetryDraw> draws = DrawSymmetries(elements, lambdas, one, rng, forced_element);
  return draws.empty() ? SymmetryDraw{} : draws.front();
}

std::vector<int> DrawSampleElements(const symmetry::Lambdas& lambdas, size_t elements, int64_t samples,
                                    std::mt19937_64& rng) {
  std::vector<double> weights(elements);
  for (size_t i = 0; i < elements; ++i) weights[i] = std::max(0.0, lambdas.AugmentFor(i));
  std::vector<int> picks(static_cast<size_t>(std::max<int64_t>(0, samples)), 0);
  if (std::none_of(weights.begin(), weights.end(), [](double w) { return w > 0; })) return picks;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int& pick : picks) {
    const size_t g = PickWeighted(weights, unit(rng));
    if (unit(rng) < weights[g]) pick = static_cast<int>(g) + 1;
  }
  return picks;
}

std::vector<symmetry::GroupElement> LearnerElements(const proto::ExperimentConfig& config) {
  return symmetry::NonIdentityElements(
      config.variant() == proto::PSE && config.symmetry().group() == proto::SymmetryConfig::D4, 1);
}

}  // namespace pse::learner
