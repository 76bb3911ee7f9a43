# The single-process trainers (pse train): each composes a simulator, a
# learner and, off-policy, a replay table in one loop. Above learner/, so that
# learner/ never includes replay/.
pse_library(pse_trainer
  SRCS trainer.cc offpolicy_trainer.cc train_log.cc symmetry_source.cc
  DEPS pse_mappo pse_warm_start pse_offpolicy pse_replay pse_rollout pse_quantifier_core pse_checkpoint_files)
