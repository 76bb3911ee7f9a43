#include "replay/replay_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>

#include <optional>
#include <set>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "replay/actor_credit.h"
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
  // The actors' work in env steps, where it went (the stale share is what flow control keeps small).
  auto& steps_family = prometheus::BuildCounter()
                           .Name("pse_replay_steps_total")
                           .Help("Env steps of the chunks received, by where they went.")
                           .Register(registry);
  auto& steps_received = steps_family.Add({{"entry", "received"}});
  auto& steps_rejected = steps_family.Add({{"entry", "rejected"}});
  auto& steps_stale = steps_family.Add({{"entry", "dropped_stale"}});
  auto& steps_full = steps_family.Add({{"entry", "dropped_full"}});
  auto& steps_served = steps_family.Add({{"entry", "served"}});
  OnPolicyStats reported;  // What the counters already carry (the buffer's counts are the truth).
  auto& credit_actors = prometheus::BuildGauge().Name("pse_replay_credit_actors").Help("Actors paced by credit now.").Register(registry).Add({});
  auto& credit_owed = prometheus::BuildGauge()
                          .Name("pse_replay_credit_outstanding_steps")
                          .Help("Env steps granted to actors and not yet arrived.")
                          .Register(registry)
                          .Add({});
  auto& credit_rounds = prometheus::BuildCounter().Name("pse_replay_credit_rounds_total").Help("Rounds granted to actors.").Register(registry).Add({});
  uint64_t rounds_reported = 0;

  const ChunkSpec spec = ChunkSpecFor(config.run_id(), task);
  OnPolicyBuffer buffer(config.services().max_policy_lag(), config.services().replay_max_bytes());
  bus::Subscriber<proto::TrajectoryChunk> chunks(ctx.bus(), bus::topics::kTrajectories);
  bus::Subscriber<proto::SampleRequest> requests(ctx.bus(), bus::topics::kSampleRequests);
  bus::Publisher<proto::SampleBatch> out(ctx.bus(), bus::topics::kSampleBatches);
  bus::Subscriber<proto::CreditRequest> credit_requests(ctx.bus(), bus::topics::kCreditRequests);
  bus::Publisher<proto::ActorCredit> credit_out(ctx.bus(), bus::topics::kActorCredit);
  CreditOptions credit_options;
  credit_options.run_id = config.run_id();
  credit_options.actor_timeout = milliseconds(static_cast<int64_t>(1000 * config.services().actor_credit_timeout_s()));
  CreditPlanner credit(credit_options);
  const bool fresh_batches = config.mappo().batch() == proto::MappoConfig::FRESH;
  const uint64_t batch_steps = uint64_t{config.mappo().rollout_steps()} * config.env().num_envs();
  auto next_credit_publish = std::chrono::steady_clock::now();
  std::set<std::string> logged_reasons;
  PendingRequests pending;  // One per learner rank.
  Ledger ledger;
  auto ledger_export = std::make_shared<LedgerExport>();
  ctx.metrics().Add(ledger_export);
  std::optional<uint64_t> learner_version;  // Newest in the learner's requests (as the off-policy service).
  spdlog::info("replay: serving {} (max policy lag {}, at most {} MB stored; actors paced to {} {} batch{} ahead)", task.name,
               config.services().max_policy_lag(), config.services().replay_max_bytes() / 1000000,
               config.services().prefetch_batches(), fresh_batches ? "FRESH" : "FIXED",
               config.services().prefetch_batches() == 1 ? "" : "es");

  // Chunks are always taken at once: a full KEEP_ALL reader would stall Cyclone's
  // delivery to this whole process, sample requests included. Actors are paced
  // by credit instead (replay/actor_credit.h).
  auto on_chunk = [&](const proto::TrajectoryChunk& c) {
    ++ledger.received;
    steps_received.Increment(static_cast<double>(c.num_steps()));
    credit.OnChunk(c.actor_id(), c.num_steps(), std::chrono::steady_clock::now());
    std::string detail;
    std::string reason = CheckChunk(c, spec, &detail);
    if (reason.empty() && VersionAhead(c.policy_version(), learner_version, &detail)) {
      reason = reject::kVersionAhead;
    }
    if (!reason.empty()) {
      ++ledger.rejected;
      steps_rejected.Increment(static_cast<double>(c.num_steps()));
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
    for (const auto& r : credit_requests.Take(milliseconds(0))) credit.OnRequest(r, std::chrono::steady_clock::now());
    for (auto& r : requests.Take(milliseconds(0))) {
      learner_version = std::max(learner_version.value_or(0), r.learner_version());
      pending.Add(std::move(r));
    }
    // Learners in the order they asked, each batch from fresh chunks no other learner gets.
    while (!pending.empty()) {
      const proto::SampleRequest& request = pending.front();
      auto taken = buffer.TakeBatch(request.min_steps(), learner_version.value_or(0), milliseconds(0), request.all_fresh());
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
    // Credit: what waiting learners asked for, and prefetch_batches more (FRESH: a round of every actor each).
    const auto now = std::chrono::steady_clock::now();
    uint64_t wanted = config.services().prefetch_batches() * (fresh_batches ? credit.FleetRoundSteps(now) : batch_steps);
    for (size_t i = 0; i < pending.size(); ++i) wanted += pending.at(i).min_steps();
    if (credit.Plan(s.size_steps, wanted, now) || now >= next_credit_publish) {
      proto::ActorCredit grants = credit.Grants();
      grants.set_learner_version(learner_version.value_or(0));
      if (!credit_out.Publish(grants)) spdlog::warn("replay: publishing actor credit timed out; the next one makes it good");
      next_credit_publish = now + milliseconds(1000);
    }
    const CreditStats cs = credit.stats(now);
    credit_actors.Set(static_cast<double>(cs.actors_live));
    credit_owed.Set(static_cast<double>(cs.outstanding_steps));
    credit_rounds.Increment(static_cast<double>(cs.rounds_granted - rounds_reported));
    rounds_reported = cs.rounds_granted;
    steps_stale.Increment(static_cast<double>(s.dropped_stale_steps - reported.dropped_stale_steps));
    steps_full.Increment(static_cast<double>(s.dropped_full_steps - reported.dropped_full_steps));
    steps_served.Increment(static_cast<double>(s.served_steps - reported.served_steps));
    stale.Increment(static_cast<double>(s.dropped_stale - reported.dropped_stale));
    if (s.dropped_full > reported.dropped_full && reported.dropped_full == 0) {
      spdlog::warn("replay: the FIFO reached services.replay_max_bytes ({} bytes); the oldest chunks are dropped "
                   "(pse_replay_dropped_total{{reason=\"full\"}})", config.services().replay_max_bytes());
    }
    full.Increment(static_cast<double>(s.dropped_full - reported.dropped_full));
    reported = s;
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
