# The symmetry quantifier: the paired-rollout estimator, the service, pse-quantifier.
pse_library(pse_quantify SRCS estimator.cc DEPS pse_sim pse_rollout)  # pse_rollout: CheckPolicyFitsTask.
pse_library(pse_quantifier_service SRCS quantifier_service.cc DEPS pse_quantify pse_core)
pse_executable(pse-quantifier SRCS main.cc DEPS pse_quantifier_service)
