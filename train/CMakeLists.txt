# The single-process trainers (pse train): each composes a simulator, a
# learner and, off-policy, a replay table in one loop. Above learner/, so that
# learner/ never includes replay/.
# train.csv's rows and the fleet's return window, without LibTorch: pse up
# writes status.csv with them.
pse_library(pse_train_log SRCS train_log.cc DEPS pse_checkpoint_files pse_sim pse_symmetry pse_proto)

pse_library(pse_trainer
  SRCS trainer.cc offpolicy_trainer.cc symmetry_source.cc
  DEPS pse_train_log pse_mappo pse_warm_start pse_offpolicy pse_replay pse_rollout pse_quantifier_core pse_checkpoint_files)
