#include "replay/replay_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>

#include <optional>
#include <set>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "replay/chunk_check.h"
#include "replay/ledger.h"
#include "replay/replay_metrics.h"
#include "replay/offpolicy_service.h"
#include "replay/onpolicy_buffer.h"
#include "replay/pending_requests.h"
#include "sim/task_specs.h"

namespace pse::replay {

void RunReplayService(ServiceContext& ctx) {
  using std::chrono::milliseconds;
  const proto::ExperimentConfig& config = ctx.config();
  const sim::TaskSpec task = sim::MakeTaskSpec(config.task(), sim::EnvOptionsFromConfig(config));
  if (config.algorithm() != proto::MAPPO) return RunOffPolicyReplay(ctx, task);
  ctx.StartMetrics(static_cast<uint16_t>(config.services().replay_metrics_port()));
  auto& registry = ctx.metrics().registry();
  ReplayMetrics m(registry);
  auto& stale = m.dropped.Add({{"reason", "stale"}});
  auto& full = m.dropped.Add({{"reason", "full"}});
  uint64_t stale_reported = 0, full_reported = 0;

  const ChunkSpec spec = ChunkSpecFor(config.run_id(), task);
  OnPolicyBuffer buffer(config.services().max_policy_lag(), config.services().replay_max_bytes());
  bus::Subscriber<proto::TrajectoryChunk> chunks(ctx.bus(), bus::topics::kTrajectories);
  bus::Subscriber<proto::SampleRequest> requests(ctx.bus(), bus::topics::kSampleRequests);
  bus::Publisher<proto::SampleBatch> out(ctx.bus(), bus::topics::kSampleBatches);
  std::set<std::string> logged_reasons;
  PendingRequests pending;  // One per learner rank.
  Ledger ledger;
  auto ledger_export = std::make_shared<LedgerExport>();
  ctx.metrics().Add(ledger_export);
  std::optional<uint64_t> learner_version;  // Newest in the learner's requests (as the off-policy service).
  spdlog::info("replay: serving {} (max policy lag {}, at most {} MB stored)", task.name,
               config.services().max_policy_lag(), config.services().replay_max_bytes() / 1000000);

  // Chunks are always taken at once: a full KEEP_ALL reader would stall Cyclone's
  // delivery to this whole process, sample requests included. Actors pace
  // themselves instead (services.actor_rounds_per_version).
  auto on_chunk = [&](const proto::TrajectoryChunk& c) {
    ++ledger.received;
    std::string detail;
    std::string reason = CheckChunk(c, spec, &detail);
    if (reason.empty() && VersionAhead(c.policy_version(), learner_version, &detail)) {
      reason = reject::kVersionAhead;
    }
    if (!reason.empty()) {
      ++ledger.rejected;
      m.dropped.Add({{"reason", reason}}).Increment();
      if (logged_reasons.insert(reason).second) {
        spdlog::warn("replay: rejected a chunk from '{}' ({}): {}; further ones are only counted", c.actor_id(), reason, detail);
      }
      return;
    }
    if (buffer.Insert(c, learner_version.value_or(0))) m.inserts.Increment();  // Stale ones are counted by the buffer.
  };
  while (!ctx.stopping()) {
    chunks.TakeEach(milliseconds(5), 256, on_chunk);
    for (auto& r : requests.Take(milliseconds(0))) {
      learner_version = std::max(learner_version.value_or(0), r.learner_version());
      pending.Add(std::move(r));
    }
    // Learners in the order they asked, each batch from fresh chunks no other learner gets.
    while (!pending.empty()) {
      const proto::SampleRequest& request = pending.front();
      auto taken = buffer.TakeBatch(request.min_steps(), learner_version.value_or(0), milliseconds(0));
      if (!taken) break;
      proto::SampleBatch batch;
      batch.set_run_id(config.run_id());
      batch.set_learner_id(request.learner_id());
      batch.set_request_id(request.request_id());
      batch.set_dropped_stale(buffer.stats().dropped_stale);
      for (auto& c : *taken) *batch.add_chunks() = std::move(c);
      if (!out.Publish(batch)) {  // Those chunks are lost; the request stays and gets fresh ones.
        ledger.lost_unsent += static_cast<uint64_t>(batch.chunks_size());
        spdlog::warn("replay: a batch for '{}' timed out on the bus", request.learner_id());
        break;
      }
      ledger.served += static_cast<uint64_t>(batch.chunks_size());
      m.served.Increment(static_cast<double>(batch.chunks_size()));
      m.batches.Increment();
      pending.PopFront();
    }
    const OnPolicyStats s = buffer.stats();
    stale.Increment(static_cast<double>(s.dropped_stale - stale_reported));  // The buffer's count is the truth.
    stale_reported = s.dropped_stale;
    if (s.dropped_full > full_reported && full_reported == 0) {
      spdlog::warn("replay: the FIFO reached services.replay_max_bytes ({} bytes); the oldest chunks are dropped "
                   "(pse_replay_dropped_total{{reason=\"full\"}})", config.services().replay_max_bytes());
    }
    full.Increment(static_cast<double>(s.dropped_full - full_reported));
    full_reported = s.dropped_full;
    m.size_chunks.Set(static_cast<double>(s.size_chunks));
    m.size_steps.Set(static_cast<double>(s.size_steps));
    m.size_bytes.Set(static_cast<double>(s.size_bytes));
    ledger.dropped_stale = s.dropped_stale;
    ledger.dropped_full = s.dropped_full;
    ledger.queued = s.size_chunks;
    ledger_export->Set(ledger);
  }
  buffer.Close();
  spdlog::info("replay: stopping");
}

}  // namespace pse::replay
