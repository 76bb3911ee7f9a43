#include "replay/replay_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <optional>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/bus/wait_set.h"
#include "replay/offpolicy_server.h"
#include "replay/onpolicy_server.h"
#include "replay/replay_metrics.h"
#include "replay/table_checkpoint.h"
#include "sim/task_specs.h"

namespace pse::replay {
namespace {

using std::chrono::milliseconds;

class BusInbox : public ReplayInbox {
 public:
  // `credit`: the server takes credit requests (on-policy). A reader nobody
  // takes from would keep the wait set triggered and the loop spinning.
  BusInbox(bus::Participant& p, bool credit)
      : chunks_(p, bus::topics::kTrajectories),
        requests_(p, bus::topics::kSampleRequests),
        credit_(p, bus::topics::kCreditRequests),
        any_(p) {
    any_.Add(chunks_);
    any_.Add(requests_);
    if (credit) any_.Add(credit_);
  }
  // The loop's one pause, so that an idle replay sleeps: up to 5 ms, until a
  // chunk or a request arrives (a learner's request used to wait out the
  // chunk reader's pause: ≈ 3 ms of every update).
  void PollChunks(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) override {
    any_.Wait(milliseconds(5));
    chunks_.TakeEach(milliseconds(0), max, each);
  }
  std::vector<proto::SampleRequest> PollRequests() override { return requests_.Take(milliseconds(0)); }
  std::vector<proto::CreditRequest> PollCreditRequests() override { return credit_.Take(milliseconds(0)); }

 private:
  bus::Subscriber<proto::TrajectoryChunk> chunks_;
  bus::Subscriber<proto::SampleRequest> requests_;
  bus::Subscriber<proto::CreditRequest> credit_;
  bus::WaitSet any_;  // Last: the subscribers it waits on outlive it.
};

class BusOutbox : public ReplayOutbox {
 public:
  explicit BusOutbox(bus::Participant& p) : batches_(p, bus::topics::kSampleBatches), credit_(p, bus::topics::kActorCredit) {}
  bool SendBatch(const proto::SampleBatch& batch) override { return batches_.Publish(batch); }
  bool SendCredit(const proto::ActorCredit& credit) override { return credit_.Publish(credit); }

 private:
  bus::Publisher<proto::SampleBatch> batches_;
  bus::Publisher<proto::ActorCredit> credit_;
};

template <typename Server>
void Serve(ServiceContext& ctx, Server& server, ReplayMetrics& metrics) {
  while (!ctx.stopping()) {
    server.RunOnce();
    metrics.Export(server.stats());
  }
  server.Close();
  spdlog::info("replay: stopping");
}

}  // namespace

void RunReplayService(ServiceContext& ctx, const std::string& table_dir) {
  const proto::ExperimentConfig& config = ctx.config();
  const sim::TaskSpec task = sim::MakeTaskSpec(config.task(), sim::EnvOptionsFromConfig(config));
  ctx.StartMetrics(static_cast<uint16_t>(config.services().replay_metrics_port()));
  BusInbox inbox(ctx.bus(), /*credit=*/config.algorithm() == proto::MAPPO);
  BusOutbox outbox(ctx.bus());
  if (config.algorithm() != proto::MAPPO) {
    ReplayMetrics metrics(ctx.metrics().registry(), ReplayMetrics::Kind::kOffPolicy);
    ctx.metrics().Add(metrics.ledger());
    std::optional<TableCheckpoints> saves;
    if (!table_dir.empty()) {
      saves.emplace(table_dir, config.services().replay_checkpoint_every(), config.run_id(), config.task());
    }
    OffPolicyServer server(config, task, &inbox, &outbox, saves ? &*saves : nullptr);
    spdlog::info("replay: serving {} episodes to off-policy learners (table {} episodes / {} MiB, batch {}; {} held; "
                 "saved every {} s to {})",
                 task.name, server.capacity(), config.off_policy().buffer_bytes() >> 20, server.batch_size(),
                 server.stats().restored, config.services().replay_checkpoint_every(), saves ? table_dir : "nowhere");
    return Serve(ctx, server, metrics);
  }
  ReplayMetrics metrics(ctx.metrics().registry(), ReplayMetrics::Kind::kOnPolicy);
  ctx.metrics().Add(metrics.ledger());
  OnPolicyServer server(config, task, &inbox, &outbox);
  const bool fresh = config.mappo().batch() == proto::MappoConfig::FRESH;
  spdlog::info("replay: serving {} (max policy lag {}, at most {} MB stored; actors paced to {} {} batch{} ahead)", task.name,
               config.services().max_policy_lag(), config.services().replay_max_bytes() / 1000000,
               config.services().prefetch_batches(), fresh ? "FRESH" : "FIXED",
               config.services().prefetch_batches() == 1 ? "" : "es");
  Serve(ctx, server, metrics);
}

}  // namespace pse::replay
