// The quantifier service: a QuantifierLoop (quantifier_loop.h) fed by the
// trajectory and weights topics, publishing SymmetryEstimate on pse_symmetry,
// with its stats and estimates as Prometheus series on its metrics port.
#pragma once

#include "core/service.h"

namespace pse::quantifier {

void RunQuantifierService(ServiceContext& ctx);

}  // namespace pse::quantifier
