# An experiment grid's numbers and plots (pure functions of the curves).
pse_library(pse_grid SRCS grid_summary.cc plots.cc seed_stats.cc DEPS pse_symmetry pse_core)

# The --variant names as config fields (pse train, bench, experiment).
pse_library(pse_variants SRCS variants.cc DEPS pse_core)

# The `pse` command, without LibTorch (pse up, status, experiment start at
# once); it execs pse-torch for the commands that need LibTorch.
pse_library(pse_command_line SRCS command_line.cc DEPS pse_core)
# pse up's status rows: the learner's wait and update shares.
pse_library(pse_learner_phases SRCS learner_phases.cc DEPS pse_core)
pse_executable(pse
  SRCS pse_main.cc config_check.cc bench_bus.cc bench_sim.cc experiment.cc up.cc bench_pipeline.cc security_init.cc chaos.cc soak.cc up_watch.cc
  DEPS pse_command_line pse_learner_phases pse_core pse_bench pse_gated_weights pse_task_specs pse_train_log pse_checkpoint_files pse_grid)
pse_executable(pse-torch
  SRCS pse_torch_main.cc quantify.cc render.cc canvas.cc train.cc bench_learn.cc bench_train.cc weights.cc weights_file.cc export_actor.cc robots.cc
  DEPS pse_command_line pse_core pse_torchscript_export pse_onnx_export pse_gated_weights pse_mocap pse_rollout pse_trainer pse_torch_bench pse_variants)
pse_use_tcmalloc(pse-torch)  # pse train and the benches train as the learner does.
add_dependencies(pse pse-torch pse-replay pse-quantifier pse-learner pse-actor)  # pse execs or starts them.
add_dependencies(pse-torch pse-robot)  # pse robots starts them.
