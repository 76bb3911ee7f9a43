#include "symmetry/estimate_check.h"

#include <cmath>

namespace pse::symmetry {
namespace {

bool UnitInterval(double x) { return std::isfinite(x) && x >= 0.0 && x <= 1.0; }

std::string Bad(const char* reason, const std::string& what, double value, std::string* detail) {
  if (detail != nullptr) *detail = what + " = " + std::to_string(value) + ", not in [0, 1]";
  return reason;
}

std::string Missing(const std::string& what, std::string* detail) {
  if (detail != nullptr) *detail = what + " is not set";
  return "no_degree";
}

}  // namespace

std::string CheckEstimate(const proto::SymmetryEstimate& e, std::string* detail) {
  // An unset D reads 0, inside [0, 1]: an empty or stray message would switch PSE off.
  if (!e.has_d_mean()) return Missing("d_mean", detail);
  if (!UnitInterval(e.d_mean())) return Bad("bad_degree", "d_mean", e.d_mean(), detail);
  if (!UnitInterval(e.lambda_augment())) return Bad("bad_lambda", "lambda_augment", e.lambda_augment(), detail);
  if (!UnitInterval(e.lambda_loss())) return Bad("bad_lambda", "lambda_loss", e.lambda_loss(), detail);
  for (const proto::GroupElementEstimate& g : e.per_element()) {
    const std::string name = "element " + std::to_string(g.quarter_turns()) + (g.reflected() ? "r" : "");
    if (g.quarter_turns() > 3) return Bad("bad_element", name + " quarter_turns", g.quarter_turns(), detail);
    if (!g.has_d_mean()) return Missing(name + " d_mean", detail);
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

std::string CheckEstimateFits(const proto::SymmetryEstimate& e, const ExpectedEstimate& expected, std::string* detail) {
  const auto differs = [detail](const std::string& what) {
    if (detail != nullptr) *detail = what;
    return std::string("other_config");
  };
  if (e.has_horizon() && e.horizon() != expected.horizon) {
    return differs("horizon " + std::to_string(e.horizon()) + ", this config's symmetry.horizon is " +
                   std::to_string(expected.horizon));
  }
  if (e.has_definition() && e.definition() != expected.definition) {
    return differs("D defined as " + e.definition() + ", this config's as " + expected.definition);
  }
  if (e.per_element_size() == 0) return "";
  std::string missing;
  for (const GroupElement& g : expected.elements) {
    bool found = false;
    for (const proto::GroupElementEstimate& el : e.per_element()) {
      found = found || (static_cast<int>(el.quarter_turns()) == g.quarter_turns() && el.reflected() == g.reflected());
    }
    if (!found) missing += (missing.empty() ? "" : ", ") + std::to_string(g.quarter_turns()) + (g.reflected() ? "r" : "");
  }
  if (!missing.empty() || e.per_element_size() != static_cast<int>(expected.elements.size())) {
    return differs(std::to_string(e.per_element_size()) + " group elements where this config's group has " +
                   std::to_string(expected.elements.size()) + (missing.empty() ? "" : " (lacking " + missing + ")"));
  }
  return "";
}

}  // namespace pse::symmetry
