#include "actor/actor_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <random>

#include "actor/actor_loop.h"
#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "sim/make_env.h"
#include "sim/task_specs.h"

namespace pse::actor {
namespace {

class BusChunkSink : public ChunkSink {
 public:
  explicit BusChunkSink(bus::Participant& p) : publisher_(p, bus::topics::kTrajectories) {}
  bool Send(const proto::TrajectoryChunk& chunk) override { return publisher_.Publish(chunk); }

 private:
  bus::Publisher<proto::TrajectoryChunk> publisher_;
};

class BusWeightsSource : public WeightsSource {
 public:
  explicit BusWeightsSource(bus::Participant& p) : subscriber_(p, bus::topics::kWeights) {}
  std::optional<proto::WeightsSnapshot> Poll() override { return subscriber_.TakeLatest(std::chrono::milliseconds(0)); }

 private:
  bus::Subscriber<proto::WeightsSnapshot> subscriber_;
};

class BusCreditLink : public CreditLink {
 public:
  BusCreditLink(bus::Participant& p, std::string run_id, std::string actor_id, uint64_t incarnation)
      : run_id_(std::move(run_id)),
        actor_id_(std::move(actor_id)),
        incarnation_(incarnation),
        grants_(p, bus::topics::kActorCredit),
        requests_(p, bus::topics::kCreditRequests) {}

  std::optional<uint64_t> RoundsAllowed() override {
    Absorb(grants_.TakeLatest(std::chrono::milliseconds(0)));
    return allowed_;
  }
  std::optional<uint64_t> LearnerVersion() override { return learner_version_; }

  // Blocks until the replay's next grant (or `timeout`): a waiting actor
  // sleeps on the topic instead of polling it.
  void WaitForGrant(std::chrono::milliseconds timeout) { Absorb(grants_.TakeLatest(timeout)); }

  void Report(uint64_t rounds_done, uint32_t round_steps) override {
    proto::CreditRequest r;
    r.set_run_id(run_id_);
    r.set_actor_id(actor_id_);
    r.set_incarnation(incarnation_);
    r.set_rounds_done(rounds_done);
    r.set_round_steps(round_steps);
    (void)requests_.Publish(r);  // A lost report is repeated while the actor waits.
  }

 private:
  void Absorb(const std::optional<proto::ActorCredit>& credit) {
    if (!credit) return;
    if (credit->has_learner_version()) learner_version_ = credit->learner_version();
    for (const auto& g : credit->grants()) {
      if (g.actor_id() == actor_id_ && g.incarnation() == incarnation_) allowed_ = g.rounds_allowed();
    }
  }

  std::string run_id_, actor_id_;
  uint64_t incarnation_;
  bus::Subscriber<proto::ActorCredit> grants_;
  bus::Publisher<proto::CreditRequest> requests_;
  std::optional<uint64_t> allowed_;
  std::optional<uint64_t> learner_version_;
};

// Stable across builds and machines (std::hash is not), so a replica's seed
// is reproducible from its id.
uint64_t Fnv1a64(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

}  // namespace

void RunActorService(ServiceContext& ctx, std::string actor_id, int index) {
  const proto::ExperimentConfig& config = ctx.config();
  if (actor_id.empty()) {
    char host[256] = "host";
    ::gethostname(host, sizeof(host) - 1);
    actor_id = std::string(host) + "-" + std::to_string(::getpid());
  }
  // index < 0: a replica (compose --scale, a Kubernetes Deployment), alone in
  // its network namespace: the base port, and a seed from its unique id.
  const bool replica = index < 0;
  const uint16_t base = static_cast<uint16_t>(config.services().actor_metrics_port());
  ctx.StartMetrics(base == 0 || replica ? base : static_cast<uint16_t>(base + index));
  auto& registry = ctx.metrics().registry();
  const prometheus::Labels labels{{"actor", actor_id}};
  auto& steps = prometheus::BuildCounter().Name("pse_env_steps_total").Help("Environment steps.").Register(registry).Add(labels);
  auto& rate = prometheus::BuildGauge().Name("pse_env_steps_per_second").Help("Environment steps per second.").Register(registry).Add(labels);
  auto& ret = prometheus::BuildGauge().Name("pse_episode_return").Help("Mean team return of the last round's episodes (the task's reported scale: the reference MAPPO's on navigation).").Register(registry).Add(labels);
  auto& ret_per_agent = prometheus::BuildGauge().Name("pse_episode_return_per_agent").Help("pse_episode_return / agents (EPyMARL's common-reward scale).").Register(registry).Add(labels);
  const int agents = sim::MakeTaskSpec(config.task(), sim::EnvOptionsFromConfig(config)).num_agents;
  // Sums, so that a reader can window many actors' episodes alike (a gauge: returns may be negative).
  auto& episodes = prometheus::BuildCounter().Name("pse_episodes_total").Help("Episodes that ended.").Register(registry).Add(labels);
  auto& return_sum = prometheus::BuildGauge().Name("pse_episode_return_sum").Help("Sum of the team returns of every episode that ended.").Register(registry).Add(labels);
  auto& version = prometheus::BuildGauge().Name("pse_policy_version").Help("Weights version in use.").Register(registry).Add(labels);
  auto& lag = prometheus::BuildGauge().Name("pse_policy_lag").Help("Newest version seen minus version in use.").Register(registry).Add(labels);
  auto& rejected = prometheus::BuildCounter()
                       .Name("pse_actor_weights_rejected_total")
                       .Help("Weights snapshots the gate adopted that would not load (another task's sizes, NaN, a "
                             "network actors do not run): the policy in use kept; each new cause logged.")
                       .Register(registry)
                       .Add(labels);
  auto& failed = prometheus::BuildCounter().Name("pse_actor_chunks_failed_total").Help("Chunks the bus did not take (after a refusal, the rest of that round is counted untried).").Register(registry).Add(labels);
  auto& wait = prometheus::BuildCounter()
                   .Name("pse_actor_wait_seconds_total")
                   .Help("Seconds idle, by cause: credit (the replay's flow control), weights (none or none newer yet).")
                   .Register(registry);
  auto& wait_credit = wait.Add({{"actor", actor_id}, {"cause", "credit"}});
  auto& wait_weights = wait.Add({{"actor", actor_id}, {"cause", "weights"}});

  ActorOptions options = ActorOptionsFromConfig(config);
  options.actor_id = actor_id;
  options.incarnation = std::random_device{}() * uint64_t{4294967296} + std::random_device{}() + 1;
  options.seed = config.seed() + (replica ? Fnv1a64(actor_id) : 1000003u * static_cast<uint64_t>(index + 1));
  options.on_weights_refused = [&ctx](const std::string& reason, const std::string& detail) {
    ctx.bus().stats().RecordDrop(bus::topics::kWeights.name, reason, detail);  // Logged once per reason, then counted.
  };
  BusChunkSink sink(ctx.bus());
  BusWeightsSource bus_weights(ctx.bus());
  BusCreditLink credit(ctx.bus(), config.run_id(), actor_id, options.incarnation);
  ActorLoop loop(options, &sink, &bus_weights, config.services().actor_credit() ? &credit : nullptr);
  spdlog::info("actor {}: {} envs of {}, seed {}, waiting for weights", actor_id, options.num_envs,
               sim::TaskName(options.task), options.seed);

  uint64_t last_steps = 0, last_failed = 0, last_episodes = 0, last_rejected = 0;
  double last_wait_credit = 0, last_wait_weights = 0;
  auto last_time = std::chrono::steady_clock::now();
  while (!ctx.stopping()) {
    const bool stepped = loop.RunRound();
    const ActorStats& s = loop.stats();
    wait_credit.Increment(s.wait_credit_seconds - last_wait_credit);
    wait_weights.Increment(s.wait_weights_seconds - last_wait_weights);
    last_wait_credit = s.wait_credit_seconds;
    last_wait_weights = s.wait_weights_seconds;
    rejected.Increment(static_cast<double>(s.weights_rejected - last_rejected));
    last_rejected = s.weights_rejected;
    // On every pass: an actor waiting for credit has adopted newer weights all the same.
    version.Set(static_cast<double>(s.policy_version));
    lag.Set(static_cast<double>(std::max(s.newest_version_seen, s.policy_version) - s.policy_version));
    if (!stepped) {
      // No policy yet, or no credit: sleep on the credit topic (a grant wakes the actor at once), not in a
      // polling loop that four idle actors would turn into a core's worth of wake-ups.
      if (config.services().actor_credit() && !options.whole_episodes) {
        credit.WaitForGrant(std::chrono::milliseconds(20));
      } else {
        ctx.SleepFor(2);
      }
      continue;
    }
    const uint64_t steps_before = last_steps;
    steps.Increment(static_cast<double>(s.env_steps - last_steps));
    failed.Increment(static_cast<double>(s.chunks_failed - last_failed));
    last_steps = s.env_steps;
    last_failed = s.chunks_failed;
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last_time).count();
    if (dt > 0) rate.Set(static_cast<double>(s.env_steps - steps_before) / dt);
    last_time = now;
    ret.Set(s.last_mean_return);
    ret_per_agent.Set(s.last_mean_return / agents);
    episodes.Increment(static_cast<double>(s.episodes - last_episodes));
    last_episodes = s.episodes;
    return_sum.Set(s.return_sum);
  }
  spdlog::info("actor {}: stopping after {} env steps", actor_id, loop.stats().env_steps);
}

}  // namespace pse::actor
