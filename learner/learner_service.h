// The learner service: a LearnerLoop wired to the bus (SampleRequest out,
// SampleBatch in, weights out, symmetry estimates in) with its metrics.
// Checkpoints go to `checkpoint_dir`; a restarted learner resumes there.
#pragma once

#include <string>

#include "core/service.h"

namespace pse::learner {

void RunLearnerService(ServiceContext& ctx, const std::string& checkpoint_dir);

}  // namespace pse::learner
