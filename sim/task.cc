#include "sim/task.h"

#include "core/error.h"

namespace pse::sim {

bool Task::GridStep(TaskPoints&, const Eigen::MatrixXf&, double, std::mt19937_64&, const symmetry::GroupElement*,
                    Eigen::VectorXf*, StepInfo*) const {
  throw Error("sim: " + spec().name + " is not a grid world");
}

}  // namespace pse::sim
