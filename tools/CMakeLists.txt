# The `pse` command.
pse_executable(pse
  SRCS pse_main.cc config_check.cc bench_bus.cc bench_sim.cc quantify.cc render.cc canvas.cc train.cc bench_learn.cc experiment.cc grid_summary.cc plots.cc up.cc bench_pipeline.cc bench_train.cc weights.cc
  DEPS pse_core pse_bench pse_torchscript_export pse_quantify pse_trainer pse_torch_bench)
add_dependencies(pse pse-replay pse-quantifier pse-learner pse-actor)  # pse up starts them.
