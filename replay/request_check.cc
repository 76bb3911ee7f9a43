#include "replay/request_check.h"

namespace pse::replay {

std::string RequestRefusal(const proto::SampleRequest& r, bool whole_episodes) {
  const std::string fix = ": start the learner with the replay's config";
  if (whole_episodes) {
    if (r.episodes() > 0) return "";
    if (r.min_steps() == 0) return "asks for 0 episodes";
    return "asks for " + std::to_string(r.min_steps()) +
           " env steps, as a MAPPO learner does; this replay serves whole episodes to an off-policy learner (QMIX, "
           "MADDPG)" + fix;
  }
  if (r.episodes() > 0) {
    return "asks for " + std::to_string(r.episodes()) +
           " whole episodes, as an off-policy learner (QMIX, MADDPG) does; this replay serves env steps to a MAPPO "
           "learner" + fix;
  }
  if (r.min_steps() == 0) return "asks for 0 env steps";
  return "";
}

proto::SampleBatch RefusedBatch(const std::string& run_id, const proto::SampleRequest& request, const std::string& why) {
  proto::SampleBatch batch;
  batch.set_run_id(run_id);
  batch.set_learner_id(request.learner_id());
  batch.set_request_id(request.request_id());
  batch.set_error(why);
  return batch;
}

}  // namespace pse::replay
