// The learner service: a LearnerLoop wired to the bus (SampleRequest out,
// SampleBatch in, weights out, symmetry estimates in) with its metrics.
// Checkpoints go to `checkpoint_dir`; a restarted learner resumes there.
#pragma once

#include <cstdint>
#include <string>

#include "core/service.h"

namespace pse::learner {

// Where this process sits among data-parallel learners.
struct LearnerPlace {
  int rank = 0;
  int learners = 1;         // services.learners unless a flag says otherwise.
  std::string rendezvous_host;  // Non-empty: instead of services.learner_rendezvous_host.
  int rendezvous_port = 0;      // > 0: instead of services.learner_rendezvous_port.
};

// The place from the flags' values (`learners` ≤ 0: the config's; `rank` < 0:
// $PSE_LEARNER_RANK, else the ordinal a Kubernetes StatefulSet puts at the
// end of the host name, learner-1 → 1, else 0). Throws pse::Error if the rank
// is not below the learner count.
LearnerPlace PlaceFromFlags(const proto::ExperimentConfig& config, int64_t rank, int64_t learners,
                            const std::string& rendezvous_host, int64_t rendezvous_port);

// With more than one learner the process first joins the learner group at
// services.learner_rendezvous_host and the rendezvous port.
//
// Training ends once the learner has trained on `env_step_budget` env steps
// (LearnerLoop::env_steps; 0: never): it writes its final checkpoint,
// measures the final weights' mode (config.eval), sets pse_learner_done to 1
// and then idles until stopped, its weights still on the topic and its
// metrics served. A learner resumed past the budget ends at once.
void RunLearnerService(ServiceContext& ctx, const std::string& checkpoint_dir, const LearnerPlace& place = {},
                       uint64_t env_step_budget = 0);

}  // namespace pse::learner
