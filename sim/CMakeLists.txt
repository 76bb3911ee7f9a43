# Bullet multi-robot worlds, the tasks and their symmetry-breaking fields.
# Only world.cc includes Bullet (its flags stay private to pse_bullet_world).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)

pse_library(pse_bullet_world SRCS world.cc DEPS Eigen3::Eigen)
target_link_libraries(pse_bullet_world PRIVATE PkgConfig::BULLET)

pse_library(pse_sim
  SRCS perlin.cc geometry.cc arena.cc env.cc make_env.cc transform_state.cc
       tasks/mpe.cc tasks/navigation.cc tasks/predator_prey.cc tasks/formation_change.cc tasks/episode_progress.cc
  DEPS pse_bullet_world pse_symmetry pse_proto)
