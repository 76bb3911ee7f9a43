// PSE's one orchestration of an update's symmetry, shared by MAPPO, QMIX and
// MADDPG: the drawn elements (element_draw.h) → the batch's copy under each
// (MakeCopies) → the consistency terms, each weighted by its λ2
// (AddConsistencyTerms, consistency.h). A learner supplies only how its own
// batch type transforms. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <functional>
#include <vector>

#include "learner/pse/element_draw.h"
#include "sim/task.h"
#include "symmetry/group.h"

namespace pse::learner {

// Carries a network's per-agent action outputs through g, whatever the
// action space: per-action columns (logits, Q-values) are permuted by the
// discrete action map, continuous rows (Gaussian means, deterministic
// actions) turn by g's matrix.
class ActionCarry {
 public:
  ActionCarry() = default;
  ActionCarry(const sim::TaskSpec& spec, const symmetry::GroupElement& g);

  // `x` (rows × A, or rows × action dim) expressed in g's frame.
  torch::Tensor operator()(const torch::Tensor& x) const;
  // Discrete actions: m[a] = g·a (DiscreteActionMap); empty otherwise.
  const std::vector<int64_t>& action_map() const { return action_map_; }

 private:
  std::vector<int64_t> action_map_;
  torch::Tensor matrix_;  // Continuous actions only.
};

// One drawn element's copy of a batch: the draw, the batch under its element
// and the carry of the networks' action outputs through it.
template <class Image>
struct Copy {
  SymmetryDraw draw;
  Image batch;
  ActionCarry carry;
};

// The copies one update uses: one per draw that transforms (augments or has a
// consistency term), in draw order, each made by `image(g)`.
template <class Image>
std::vector<Copy<Image>> MakeCopies(const sim::TaskSpec& spec, const std::vector<symmetry::GroupElement>& elements,
                                    const std::vector<SymmetryDraw>& draws,
                                    const std::function<Image(const symmetry::GroupElement&)>& image) {
  std::vector<Copy<Image>> copies;
  for (const SymmetryDraw& d : draws) {
    if (!d.transformed()) continue;
    const symmetry::GroupElement& g = elements.at(d.element);
    copies.push_back(Copy<Image>{d, image(g), ActionCarry(spec, g)});
  }
  return copies;
}

// The copies' draws, in order: what AddConsistencyTerms weights (its k
// indexes the copies).
template <class Image>
std::vector<SymmetryDraw> DrawsOf(const std::vector<Copy<Image>>& copies) {
  std::vector<SymmetryDraw> draws;
  for (const Copy<Image>& c : copies) draws.push_back(c.draw);
  return draws;
}

// How many copies join the batch as training data (they augment).
template <class Image>
int AugmentingCopies(const std::vector<Copy<Image>>& copies) {
  int n = 0;
  for (const Copy<Image>& c : copies) n += c.draw.augment ? 1 : 0;
  return n;
}

// The first augmenting copy's element, 1-based (0: none), for the stats.
template <class Image>
int FirstAugmentElement(const std::vector<Copy<Image>>& copies) {
  for (const Copy<Image>& c : copies) {
    if (c.draw.augment) return c.draw.augment_element();
  }
  return 0;
}

}  // namespace pse::learner
