# The symmetry quantifier: its transport-free core (the windowed estimator
# that pse train uses too, and the loop the service runs; the estimator
# itself is rollout/symmetry_estimator), the DDS service and the
# pse-quantifier binary.
pse_library(pse_quantifier_core SRCS symmetry_window.cc quantifier_loop.cc DEPS pse_rollout)
pse_library(pse_quantifier_service SRCS quantifier_service.cc DEPS pse_quantifier_core pse_core)
pse_executable(pse-quantifier SRCS main.cc DEPS pse_quantifier_service)
