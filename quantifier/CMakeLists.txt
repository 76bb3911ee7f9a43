# The symmetry quantifier: the paired-rollout estimator (the service comes later).
pse_library(pse_quantify SRCS estimator.cc DEPS pse_sim)
