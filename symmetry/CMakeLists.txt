# Layouts, group actions, the symmetry degree D and its statistics.
pse_library(pse_symmetry SRCS layout.cc group.cc degree.cc schedule.cc estimate_check.cc copy_novelty.cc DEPS Eigen3::Eigen pse_proto)
