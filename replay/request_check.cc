#include "replay/request_check.h"

#include <spdlog/spdlog.h>

namespace pse::replay {

std::string RequestRefusal(const proto::SampleRequest& r, std::optional<size_t> table_capacity) {
  const std::string fix = ": start the learner with the replay's config";
  if (table_capacity) {
    if (r.episodes() > *table_capacity) {
      return "asks for " + std::to_string(r.episodes()) + " episodes; this table serves 1 to " +
             std::to_string(*table_capacity) + " (off_policy.buffer_episodes)";
    }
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

void RequestRefusals::Refuse(const proto::SampleRequest& request, const std::string& why) {
  ++count_;
  if (learners_.insert(request.learner_id()).second) {
    spdlog::warn("replay: refused a request from '{}': {}; its further refusals are only counted",
                 request.learner_id(), why);
  }
  proto::SampleBatch batch;
  batch.set_run_id(run_id_);
  batch.set_learner_id(request.learner_id());
  batch.set_request_id(request.request_id());
  batch.set_error(why);
  // Unsent, the learner's next copy of the request (every second) is refused again.
  if (!outbox_->SendBatch(batch)) spdlog::warn("replay: the refusal for '{}' timed out on the bus", request.learner_id());
}

void RequestIntake::Take(std::vector<proto::SampleRequest> requests, Clock::time_point now,
                         const std::function<void(const proto::SampleRequest&)>& accepted) {
  for (auto& r : requests) {
    if (const std::string why = RequestRefusal(r, table_capacity_); !why.empty()) {
      refusals_.Refuse(r, why);
      continue;
    }
    accepted(r);
    pending_.Add(std::move(r), now);
  }
  pending_.DropSilent(now);
}

}  // namespace pse::replay
