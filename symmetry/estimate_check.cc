#include "symmetry/estimate_check.h"

#include <cmath>

namespace pse::symmetry {
namespace {

bool UnitInterval(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

std::string Bad(const char* reason, const std::string& what, double value, std::string* detail) {
  if (detail != nullptr) *detail = what + " = " + std::to_string(value) + ", not in [0, 1]";
  return reason;
}

}  // namespace

std::string CheckEstimate(const proto::SymmetryEstimate& e, std::string* detail) {
  if (!UnitInterval(e.d_mean())) return Bad("bad_degree", "d_mean", e.d_mean(), detail);
  if (!UnitInterval(e.lambda_augment())) return Bad("bad_lambda", "lambda_augment", e.lambda_augment(), detail);
  if (!UnitInterval(e.lambda_loss())) return Bad("bad_lambda", "lambda_loss", e.lambda_loss(), detail);
  for (const proto::GroupElementEstimate& g : e.per_element()) {
    const std::string name = "element " + std::to_string(g.quarter_turns()) + (g.reflected() ? "r" : "");
    if (g.quarter_turns() > 3) return Bad("bad_element", name + " quarter_turns", g.quarter_turns(), detail);
    if (!UnitInterval(g.d_mean())) return Bad("bad_element", name + " d_mean", g.d_mean(), detail);
    if (g.has_lambda_augment() && !UnitInterval(g.lambda_augment())) {
      return Bad("bad_element", name + " lambda_augment", g.lambda_augment(), detail);
    }
    if (g.has_lambda_loss() && !UnitInterval(g.lambda_loss())) {
      return Bad("bad_element", name + " lambda_loss", g.lambda_loss(), detail);
    }
  }
  return "";
}

}  // namespace pse::symmetry
