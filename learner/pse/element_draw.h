// Which symmetry a learner uses in one update: the group elements g, whether
// the batch is joined by its transformed copy (probability λ1_g) and the
// consistency loss weight (λ2_g). The one draw MAPPO, QMIX and MADDPG share,
// so λ means the same thing for all three. Pure; the caller owns the stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "proto/config.pb.h"
#include "symmetry/group.h"
#include "symmetry/schedule.h"

namespace pse::learner {

struct SymmetryDraw {
  size_t element = 0;            // Index into the learner's non-identity elements.
  bool augment = false;          // Join the batch with its copy under g.
  double loss_weight = 0;        // λ2 of g; 0: no consistency term.
  bool consistency() const { return loss_weight > 0; }
  bool transformed() const { return augment || consistency(); }  // The copy under g is needed.
  int augment_element() const { return augment ? static_cast<int>(element) + 1 : 0; }  // 1-based; 0: none.
};

// How the elements of one update are picked (config: symmetry.element_draw, symmetry.copies).
struct DrawParams {
  bool by_lambda = false;  // Weight g by λ1_g (by λ2_g when no λ1_g is positive) instead of uniformly.
  int copies = 1;          // Distinct elements per update; 0: every element that can be drawn.
};
DrawParams DrawParamsFromConfig(const proto::ExperimentConfig& config);

// Draws `params.copies` distinct elements, each as: r ~ U[0, 1], then g (in
// that order: runs stay reproducible across versions), augmenting when
// r < λ1_g. Uniform draws may return elements with λ1_g = λ2_g = 0 (not
// transformed); weighted ones only elements with weight > 0, and none when
// every weight is 0. `forced_element` (1-based, 0: none) returns that one
// element, augmenting (tests).
std::vector<SymmetryDraw> DrawSymmetries(const std::vector<symmetry::GroupElement>& elements,
                                         const symmetry::Lambdas& lambdas, const DrawParams& params,
                                         std::mt19937_64& rng, int forced_element = 0);

// One element (copies = 1): what QMIX and MADDPG use. Nothing drawn reads as
// a draw that neither augments nor has a loss weight.
SymmetryDraw DrawSymmetry(const std::vector<symmetry::GroupElement>& elements, const symmetry::Lambdas& lambdas,
                          const DrawParams& params, std::mt19937_64& rng, int forced_element = 0);

// symmetry.augment: IN_PLACE — for each of `samples` samples, which copy
// stands in for it: 0 the sample itself, k + 1 element k. Per sample: u ~
// U[0, 1) picks g with weight λ1_g, then r ~ U[0, 1) keeps it when r < λ1_g.
// All zeros when no λ1_g is positive (and the stream does not move).
std::vector<int> DrawSampleElements(const symmetry::Lambdas& lambdas, size_t elements, int64_t samples,
                                    std::mt19937_64& rng);

// The elements a learner draws from: the paper's rotations for se and for pse
// with group C4, the dihedral group for pse with group D4; spatial part only.
std::vector<symmetry::GroupElement> LearnerElements(const proto::ExperimentConfig& config);

}  // namespace pse::learner
