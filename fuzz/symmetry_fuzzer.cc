// Bytes off pse_symmetry → SymmetryEstimate → the learner's check: an
// estimate is either dropped with a reason or every coefficient a learner
// reads from it is a finite value in [0, 1].
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "proto/symmetry.pb.h"
#include "symmetry/estimate_check.h"

namespace {

void RequireUnit(double x) {
  if (!(std::isfinite(x) && x >= 0.0 && x <= 1.0)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pse::proto::SymmetryEstimate estimate;
  if (!estimate.ParseFromArray(data, static_cast<int>(size))) return 0;
  std::string detail;
  if (!pse::symmetry::CheckEstimate(estimate, &detail).empty()) {
    if (detail.empty()) std::abort();  // A refusal always says what is wrong.
    return 0;
  }
  RequireUnit(estimate.d_mean());
  RequireUnit(estimate.lambda_augment());
  RequireUnit(estimate.lambda_loss());
  for (const auto& g : estimate.per_element()) {
    if (g.quarter_turns() > 3) std::abort();
    if (g.has_lambda_augment()) RequireUnit(g.lambda_augment());
    if (g.has_lambda_loss()) RequireUnit(g.lambda_loss());
  }
  return 0;
}
