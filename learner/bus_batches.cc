#include "learner/bus_batches.h"

#include <spdlog/spdlog.h>

#include <iterator>
#include <utility>

#include "core/bus/topics.h"
#include "core/error.h"

namespace pse::learner {

using std::chrono::milliseconds;

BusBatches::BusBatches(bus::Participant& participant, std::string learner_id, bool all_fresh)
    : id_(std::move(learner_id)),
      all_fresh_(all_fresh),
      requests_(participant, bus::topics::kSampleRequests),
      batches_(participant, bus::topics::kSampleBatches) {}

std::optional<std::vector<proto::TrajectoryChunk>> BusBatches::Next(uint32_t min_steps, uint64_t learner_version,
                                                                    milliseconds timeout) {
  proto::SampleRequest request;
  request.set_min_steps(min_steps);
  if (all_fresh_) request.set_all_fresh(true);
  auto batch = Ask(request, learner_version, timeout);
  if (!batch) return std::nullopt;
  auto& chunks = *batch->mutable_chunks();  // Moved, not copied: a batch is megabytes.
  return std::vector<proto::TrajectoryChunk>(std::make_move_iterator(chunks.begin()),
                                             std::make_move_iterator(chunks.end()));
}

std::optional<BatchSource::Episodes> BusBatches::SampleEpisodes(uint32_t episodes, uint64_t learner_version,
                                                                milliseconds timeout) {
  proto::SampleRequest request;
  request.set_episodes(episodes);
  auto batch = Ask(request, learner_version, timeout);
  if (!batch) return std::nullopt;
  Episodes out;
  auto& chunks = *batch->mutable_chunks();
  out.chunks.assign(std::make_move_iterator(chunks.begin()), std::make_move_iterator(chunks.end()));
  out.inserted_steps = batch->inserted_steps();
  return out;
}

std::optional<proto::SampleBatch> BusBatches::Ask(proto::SampleRequest request, uint64_t learner_version,
                                                  milliseconds timeout) {
  request.set_learner_id(id_);
  request.set_learner_version(learner_version);
  const bool same_as_unanswered = unanswered_ && unanswered_->min_steps() == request.min_steps() &&
                                  unanswered_->episodes() == request.episodes() &&
                                  unanswered_->all_fresh() == request.all_fresh() &&
                                  unanswered_->learner_version() == request.learner_version();
  request.set_request_id(same_as_unanswered ? unanswered_->request_id() : ++request_id_);
  unanswered_.reset();
  auto answer = [&](milliseconds wait) -> std::optional<proto::SampleBatch> {
    for (auto& b : batches_.Take(wait)) {
      if (b.learner_id() != id_ || b.request_id() != request.request_id()) continue;  // Another learner's, or stale.
      if (b.has_error()) throw RequestRefused("the replay refused the sample request: " + b.error());
      return std::move(b);
    }
    return std::nullopt;
  };
  // The answer to a carried-over request may have come while this learner was
  // busy elsewhere (a group barrier, a checkpoint): asking again first would
  // have the replay, 2 s after its serve, take it for a lost batch and serve twice.
  if (same_as_unanswered) {
    if (auto batch = answer(milliseconds(0))) return batch;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    if (std::chrono::steady_clock::now() >= next_send) {
      if (!requests_.Publish(request)) spdlog::warn("learner: sample request timed out on the bus");
      next_send = std::chrono::steady_clock::now() + milliseconds(1000);
    }
    if (auto batch = answer(milliseconds(20))) return batch;
  }
  unanswered_ = request;
  return std::nullopt;
}

}  // namespace pse::learner
