# Bullet multi-robot worlds, the tasks and their symmetry-breaking fields.
# Only world.cc includes Bullet (its flags stay private to pse_bullet_world).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)

pse_library(pse_bullet_world SRCS world.cc DEPS Eigen3::Eigen)
target_link_libraries(pse_bullet_world PRIVATE PkgConfig::BULLET)

# Task specs, env options and formation change's observations without a world: what
# the replay and robots' policy nodes link (no Bullet).
pse_library(pse_task_specs
  SRCS task_specs.cc geometry.cc tasks/mpe.cc tasks/navigation_spec.cc tasks/predator_prey_spec.cc
       tasks/formation_change_spec.cc tasks/formation_change_observer.cc tasks/wildlife_spec.cc
  DEPS pse_symmetry pse_proto)

pse_library(pse_sim
  SRCS perlin.cc arena.cc env.cc make_env.cc transform_state.cc
       tasks/navigation.cc tasks/predator_prey.cc tasks/formation_change.cc tasks/episode_progress.cc
       tasks/wildlife.cc task.cc
  DEPS pse_task_specs pse_bullet_world pse_symmetry pse_proto)
