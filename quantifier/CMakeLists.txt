# The symmetry quantifier service (its estimator is rollout/symmetry_estimator)
# and the pse-quantifier binary.
pse_library(pse_quantifier_service SRCS quantifier_service.cc DEPS pse_rollout pse_core)
pse_executable(pse-quantifier SRCS main.cc DEPS pse_quantifier_service)
