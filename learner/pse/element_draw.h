// Which symmetry a learner uses in one update: the group element g, whether
// the batch is joined by its transformed copy (probability λ1_g) and the
// consistency loss weight (λ2_g). The one draw MAPPO, QMIX and MADDPG share,
// so λ means the same thing for all three. Pure; the caller owns the stream.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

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

// Draws r ~ U[0, 1] and then g uniformly among `elements` (in that order:
// runs stay reproducible across versions); augments when r < λ1_g.
// `forced_element` (1-based, 0: none) fixes g and forces augmentation (tests).
SymmetryDraw DrawSymmetry(const std::vector<symmetry::GroupElement>& elements, const symmetry::Lambdas& lambdas,
                          std::mt19937_64& rng, int forced_element = 0);

// The elements a learner draws from: the paper's rotations for se and for pse
// with group C4, the dihedral group for pse with group D4; spatial part only.
std::vector<symmetry::GroupElement> LearnerElements(const proto::ExperimentConfig& config);

}  // namespace pse::learner
