// Validation of a SymmetryEstimate off the bus before a learner uses its λ:
// a NaN or out-of-range coefficient from a corrupt or forged estimate would
// otherwise set the augmentation probability and the consistency loss weight.
#pragma once

#include <string>

#include "proto/symmetry.pb.h"

namespace pse::symmetry {

// "" when usable; else the drop reason ("bad_lambda", "bad_degree",
// "bad_element"), with what is wrong in *detail.
std::string CheckEstimate(const proto::SymmetryEstimate& estimate, std::string* detail);

}  // namespace pse::symmetry
