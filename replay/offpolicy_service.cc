#include "replay/offpolicy_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <optional>
#include <set>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/error.h"
#include "replay/chunk_check.h"
#include "replay/replay_metrics.h"
#include "replay/offpolicy_table.h"
#include "replay/pending_requests.h"
#include "rollout/episode_check.h"

namespace pse::replay {

void RunOffPolicyReplay(ServiceContext& ctx, const sim::TaskSpec& task) {
  using std::chrono::milliseconds;
  const proto::ExperimentConfig& config = ctx.config();
  const proto::OffPolicyConfig& op = config.off_policy();
  ctx.StartMetrics(static_cast<uint16_t>(config.services().replay_metrics_port()));
  auto& registry = ctx.metrics().registry();
  ReplayMetrics m(registry);
  auto& refused = prometheus::BuildCounter().Name("pse_replay_requests_refused_total").Help("Sample requests that cannot be served.").Register(registry).Add({});
  auto& waits = prometheus::BuildCounter().Name("pse_replay_limiter_waits_total").Help("Inserts and samples the rate limiter held back.").Register(registry);
  auto& insert_waits = waits.Add({{"op", "insert"}});
  auto& sample_waits = waits.Add({{"op", "sample"}});
  auto& evicted = m.dropped.Add({{"reason", "evicted"}});
  auto& overflow = m.dropped.Add({{"reason", "limiter_overflow"}});

  const size_t batch_size = std::max(1u, op.batch_episodes());
  RateLimiterOptions limiter;
  limiter.samples_per_insert = double(batch_size);  // One update per inserted episode (supplement Table 2).
  limiter.tolerance = double(batch_size) * 64;      // About 64 updates or episodes of slack either way.
  limiter.min_size = batch_size;
  OffPolicyTable table(std::max<size_t>(op.buffer_episodes(), batch_size), limiter, config.seed() * 6151u + 5,
                       static_cast<size_t>(op.buffer_bytes()));
  const size_t queue_bound = 4 * batch_size + 256;  // Episodes waiting for the limiter.
  const ChunkSpec spec = ChunkSpecFor(config.run_id(), task, /*whole_episodes=*/true);
  bus::Subscriber<proto::TrajectoryChunk> chunks(ctx.bus(), bus::topics::kTrajectories);
  bus::Subscriber<proto::SampleRequest> requests(ctx.bus(), bus::topics::kSampleRequests);
  bus::Publisher<proto::SampleBatch> out(ctx.bus(), bus::topics::kSampleBatches);
  std::set<std::string> logged_reasons;
  std::deque<proto::TrajectoryChunk> waiting;
  PendingRequests pending;  // One per learner rank.
  std::string waits_counted_for;  // The request whose wait is already counted.
  uint64_t inserted_steps = 0, inserted = 0, evicted_reported = 0;
  spdlog::info("replay: serving {} episodes to off-policy learners (table {} episodes / {} MiB, batch {})", task.name,
               table.capacity(), op.buffer_bytes() >> 20, batch_size);

  auto reject = [&](const std::string& reason, const std::string& from, const std::string& detail) {
    m.dropped.Add({{"reason", reason}}).Increment();
    if (logged_reasons.insert(reason).second) {
      spdlog::warn("replay: rejected a chunk from '{}' ({}): {}; further ones are only counted", from, reason, detail);
    }
  };
  std::optional<uint64_t> learner_version;  // Newest in the learner's requests.
  auto on_chunk = [&](const proto::TrajectoryChunk& c) {
    std::string detail;
    const std::string reason = CheckChunk(c, spec, &detail);
    if (!reason.empty()) return reject(reason, c.actor_id(), detail);
    if (VersionAhead(c.policy_version(), learner_version, &detail)) return reject(reject::kVersionAhead, c.actor_id(), detail);
    try {
      rollout::CheckEpisode(c, task);
    } catch (const Error& e) {
      return reject(reject::kNotAnEpisode, c.actor_id(), e.what());
    }
    waiting.push_back(c);
    if (waiting.size() > queue_bound) {  // The learner is far behind: keep the newest.
      waiting.pop_front();
      overflow.Increment();
    }
  };
  while (!ctx.stopping()) {
    chunks.TakeEach(milliseconds(5), 256, on_chunk);
    while (!waiting.empty()) {
      const uint64_t steps = waiting.front().num_steps();
      if (!table.Insert(waiting.front(), milliseconds(0))) {
        insert_waits.Increment();
        break;
      }
      waiting.pop_front();
      m.inserts.Increment();
      inserted_steps += steps;
      ++inserted;
    }
    for (auto& r : requests.Take(milliseconds(0))) {
      learner_version = std::max(learner_version.value_or(0), r.learner_version());
      pending.Add(std::move(r));
    }
    while (!pending.empty()) {
      const proto::SampleRequest& request = pending.front();
      proto::SampleBatch batch;
      batch.set_run_id(config.run_id());
      batch.set_learner_id(request.learner_id());
      batch.set_request_id(request.request_id());
      const size_t n = request.episodes();
      std::optional<std::vector<proto::TrajectoryChunk>> sampled;
      if (n == 0 || n > table.capacity()) {
        batch.set_error("asked for " + std::to_string(n) + " episodes; this table serves 1 to " +
                        std::to_string(table.capacity()) + " (off_policy.buffer_episodes)");
        refused.Increment();
        spdlog::warn("replay: refused a request from '{}': {}", request.learner_id(), batch.error());
      } else if ((sampled = table.Sample(n, milliseconds(0)))) {
        for (auto& c : *sampled) *batch.add_chunks() = std::move(c);
      } else {
        const std::string key = request.learner_id() + "/" + std::to_string(request.request_id());
        if (waits_counted_for != key && table.size() >= limiter.min_size) sample_waits.Increment();
        waits_counted_for = key;
        break;  // The limiter holds samples until more is inserted.
      }
      batch.set_inserted_steps(inserted_steps);
      if (!out.Publish(batch)) {
        spdlog::warn("replay: a batch for '{}' timed out on the bus", request.learner_id());
        break;
      }
      m.served.Increment(static_cast<double>(batch.chunks_size()));
      if (!batch.has_error()) m.batches.Increment();
      pending.PopFront();
    }
    const uint64_t ev = table.evicted();
    evicted.Increment(static_cast<double>(ev - evicted_reported));
    evicted_reported = ev;
    m.size_chunks.Set(static_cast<double>(table.size()));
    m.size_bytes.Set(static_cast<double>(table.bytes()));
    // Steps stored, from the mean episode length (episodes are evicted whole).
    m.size_steps.Set(inserted == 0 ? 0.0 : double(table.size()) * double(inserted_steps) / double(inserted));
  }
  table.Close();
  spdlog::info("replay: stopping");
}

}  // namespace pse::replay
