// Validation of a SymmetryEstimate off the bus before a learner uses its λ:
// a NaN or out-of-range coefficient from a corrupt or forged estimate would
// otherwise set the augmentation probability and the consistency loss weight.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "proto/symmetry.pb.h"
#include "symmetry/group.h"

namespace pse::symmetry {

// "" when usable; else the drop reason ("no_degree": D or an element's D_g
// unset, "bad_lambda", "bad_degree", "bad_element"), with what is wrong in *detail.
std::string CheckEstimate(const proto::SymmetryEstimate& estimate, std::string* detail);

// How a learner's config says D is measured: what its quantifier stamps on
// every estimate (rollout::ExpectedEstimateFromConfig builds it).
struct ExpectedEstimate {
  uint32_t horizon = 1;
  std::string definition;              // rollout::DegreeDefinition::Name(), e.g. "state_change/shared".
  std::vector<GroupElement> elements;  // The non-identity elements, one D_g each.
};

// "" when `estimate` was measured as `expected` says (a field it leaves unset
// is not checked); else "other_config": a quantifier started with another
// config under this run id (its D answers another question, and an element
// it lacks would silently take the overall D), with what differs in *detail.
std::string CheckEstimateFits(const proto::SymmetryEstimate& estimate, const ExpectedEstimate& expected,
                              std::string* detail);

}  // namespace pse::symmetry
