// pse-quantifier: the symmetry-quantifier service (quantifier/quantifier_service.h).
#include <cstdio>

#include "quantifier/quantifier_service.h"

int main(int argc, char** argv) {
  try {
    pse::ServiceContext ctx("quantifier", std::vector<std::string>(argv + 1, argv + argc),
                            pse::Flags("pse-quantifier --config FILE",
                                       "Estimates the symmetry degree D from the trajectory stream and publishes λ."));
    if (ctx.help_shown()) return 0;
    pse::quantifier::RunQuantifierService(ctx);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-quantifier: %s\n", e.what());
    return 1;
  }
}
