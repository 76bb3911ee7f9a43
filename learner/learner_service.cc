#include "learner/learner_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <random>

#include "core/bus/publisher.h"
#include "core/config/config.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "symmetry/estimate_check.h"
#include "learner/learner_loop.h"
#include "core/error.h"
#include "core/worker_thread.h"
#include "learner/bus_batches.h"
#include "learner/learner_group.h"
#include "learner/mappo/mappo.h"
#include "nn/torch_policy.h"
#include "rollout/policy_eval.h"
#include "rollout/symmetry_estimator.h"

namespace pse::learner {
namespace {

using std::chrono::milliseconds;

class BusWeights : public WeightsSink {
 public:
  // A new epoch per learner process: actors follow one (rollout/weights_gate.h).
  BusWeights(bus::Participant& p, std::string run_id)
      : run_id_(std::move(run_id)),
        epoch_(std::random_device{}() * uint64_t{4294967296} + std::random_device{}() + 1),
        epoch_started_ms_(std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::system_clock::now().time_since_epoch()).count()),
        publisher_(p, bus::topics::kWeights) {}
  bool Publish(const proto::WeightsSnapshot& w) override {
    proto::WeightsSnapshot out = w;
    out.set_run_id(run_id_);
    out.set_learner_epoch(epoch_);
    out.set_epoch_started_unix_ms(epoch_started_ms_);
    out.set_created_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::system_clock::now().time_since_epoch()).count());
    return publisher_.Publish(out);
  }

 private:
  std::string run_id_;
  uint64_t epoch_;
  int64_t epoch_started_ms_;
  bus::Publisher<proto::WeightsSnapshot> publisher_;
};

// Estimates without a D, whose D or λ are not finite values in [0, 1], or that were
// measured another way than this config says (horizon, definition, group
// elements: a quantifier of another config under this run id), are dropped,
// logged once per reason and counted (pse_bus_dropped_total{topic="pse_symmetry"}).
class BusSymmetry : public SymmetryFeed {
 public:
  BusSymmetry(bus::Participant& p, const proto::ExperimentConfig& config)
      : participant_(p), subscriber_(p, bus::topics::kSymmetry), expected_(rollout::ExpectedEstimateFromConfig(config)) {}
  std::optional<proto::SymmetryEstimate> Poll() override {
    std::optional<proto::SymmetryEstimate> e = subscriber_.TakeLatest(milliseconds(0));
    if (!e) return e;
    std::string detail;
    std::string reason = symmetry::CheckEstimate(*e, &detail);
    if (reason.empty()) reason = symmetry::CheckEstimateFits(*e, expected_, &detail);
    if (reason.empty()) return e;
    participant_.stats().RecordDrop(bus::topics::kSymmetry.name, reason, detail);
    return std::nullopt;
  }

 private:
  bus::Participant& participant_;
  bus::Subscriber<proto::SymmetryEstimate> subscriber_;
  symmetry::ExpectedEstimate expected_;
};

}  // namespace

LearnerPlace PlaceFromFlags(const proto::ExperimentConfig& config, int64_t rank, int64_t learners,
                            const std::string& rendezvous_host, int64_t rendezvous_port) {
  if (learners <= 0) learners = config.services().learners();
  if (const std::string why = config::LearnerGroupRefusal(config, learners); !why.empty()) {
    throw Error("learner: " + std::to_string(learners) + " learners: " + why);
  }
  std::string from = "--rank";
  if (rank < 0 && learners > 1) {
    if (const char* env = std::getenv("PSE_LEARNER_RANK"); env != nullptr && *env != '\0') {
      from = "PSE_LEARNER_RANK";
      rank = std::strtoll(env, nullptr, 10);
    } else {
      char host[256] = {};
      ::gethostname(host, sizeof(host) - 1);
      const std::string name = host;
      const size_t dash = name.find_last_of('-');
      if (dash != std::string::npos && dash + 1 < name.size() &&
          name.find_first_not_of("0123456789", dash + 1) == std::string::npos) {
        from = "host name " + name;
        rank = std::stoll(name.substr(dash + 1));
      }
    }
  }
  if (rank < 0) rank = 0;
  if (rank >= learners) {
    throw Error("learner: rank " + std::to_string(rank) + " (from " + from + ") is not below the learner count " +
                std::to_string(learners));
  }
  if (rendezvous_port < 0 || rendezvous_port > 65535) throw Error("learner: bad --rendezvous-port " + std::to_string(rendezvous_port));
  LearnerPlace place;
  place.rank = static_cast<int>(rank);
  place.learners = static_cast<int>(learners);
  place.rendezvous_host = rendezvous_host;
  place.rendezvous_port = static_cast<int>(rendezvous_port);
  return place;
}

void RunLearnerService(ServiceContext& ctx, const std::string& checkpoint_dir, const LearnerPlace& place,
                       uint64_t env_step_budget) {
  const proto::ExperimentConfig& config = ctx.config();
  const int learners = place.learners, rank = place.rank, rendezvous_port = place.rendezvous_port;
  // Every rank on its configured port: one per pod (Kubernetes) or machine;
  // pse up gives ranks > 0 a free port (--metrics-port 0).
  ctx.StartMetrics(static_cast<uint16_t>(config.services().learner_metrics_port()));
  SetLearnerThreads(static_cast<int>(config.services().learner_threads()));
  auto& registry = ctx.metrics().registry();
  auto& iteration = prometheus::BuildGauge().Name("pse_learner_iteration").Help("Updates done (the weights version).").Register(registry).Add({});
  auto& loss = prometheus::BuildGauge().Name("pse_learner_loss").Help("Losses of the last update.").Register(registry);
  auto& update_s = prometheus::BuildGauge().Name("pse_learner_update_seconds").Help("Duration of the last update.").Register(registry).Add({});
  auto& rate = prometheus::BuildGauge().Name("pse_learner_samples_per_second").Help("Agent samples per second of update.").Register(registry).Add({});
  auto& lambda = prometheus::BuildGauge().Name("pse_learner_lambda").Help("PSE coefficient in use.").Register(registry);
  auto& trained = prometheus::BuildCounter()
                      .Name("pse_learner_trained_steps_total")
                      .Help("Env steps of the batches this rank trained on (MAPPO).")
                      .Register(registry)
                      .Add({});
  uint64_t trained_reported = 0;
  auto& rejected = prometheus::BuildCounter()
                       .Name("pse_learner_batches_rejected_total")
                       .Help("Batches dropped before training: chunks that did not form one, shapes, NaN.")
                       .Register(registry)
                       .Add({});
  uint64_t rejected_reported = 0;
  auto& skipped = prometheus::BuildCounter()
                      .Name("pse_learner_skipped_steps_total")
                      .Help("MAPPO optimiser steps skipped because their gradient was not finite (the weights kept).")
                      .Register(registry)
                      .Add({});
  uint64_t skipped_reported = 0;
  auto& time_family = prometheus::BuildCounter()
                          .Name("pse_learner_seconds_total")
                          .Help("Learner wall time by phase: wait (for a batch), prepare (chunks to batch), update.")
                          .Register(registry);
  auto& wait_s = time_family.Add({{"phase", "wait"}});
  auto& prepare_s = time_family.Add({{"phase", "prepare"}});
  auto& updating_s = time_family.Add({{"phase", "update"}});
  double wait_reported = 0, prepare_reported = 0;

  auto& rank_gauge = prometheus::BuildGauge().Name("pse_learner_rank").Help("Data-parallel rank of this learner.").Register(registry).Add({});
  auto& checksum = prometheus::BuildGauge()
                       .Name("pse_learner_weights_checksum")
                       .Help("First 48 bits of the SHA-256 of the weights: equal on every rank.")
                       .Register(registry)
                       .Add({{"rank", std::to_string(rank)}});
  auto& collective_s = prometheus::BuildGauge()
                           .Name("pse_learner_collective_seconds")
                           .Help("Seconds spent in the learner group's all-reduces and broadcasts so far.")
                           .Register(registry)
                           .Add({});
  rank_gauge.Set(rank);
  // The deployed policy's own measures (config.eval), on rank 0 only.
  auto& eval_family = prometheus::BuildGauge()
                          .Name("pse_eval")
                          .Help("The mode policy over config.eval episodes: return, success and risky-state rate.")
                          .Register(registry);
  auto& eval_version = prometheus::BuildGauge()
                           .Name("pse_eval_version")
                           .Help("Weights version of the newest pse_eval, set after its measures (0 before the first, or version 0 measured).")
                           .Register(registry)
                           .Add({});
  // MAPPO's iterations only: an off-policy learner's versions count single updates.
  const uint32_t eval_every = rank == 0 && config.algorithm() == proto::MAPPO ? config.eval().every_iterations() : 0;
  std::atomic<int64_t> evaluated_version{-1};
  auto evaluate = [&](const proto::WeightsSnapshot& snapshot) {
    try {
      const rollout::EvalResult e = rollout::EvaluateModeDuringTraining(*nn::MakePolicy(snapshot), config);
      eval_family.Add({{"measure", "return"}}).Set(e.mean_return);
      eval_family.Add({{"measure", "success"}}).Set(e.success_rate);
      if (e.defines_risky) eval_family.Add({{"measure", "risky"}}).Set(e.risky_state_rate);
      eval_version.Set(static_cast<double>(snapshot.version()));
      evaluated_version = static_cast<int64_t>(snapshot.version());
    } catch (const std::exception& e) {  // Training goes on without its measures.
      spdlog::error("learner: evaluating version {} failed: {}", snapshot.version(), e.what());
    } catch (...) {
      spdlog::error("learner: evaluating version {} failed", snapshot.version());
    }
  };
  WorkerThread evaluator;  // Declared after what its task uses, so it finishes (and joins) first.

  auto& env_steps = prometheus::BuildGauge()
                        .Name("pse_learner_env_steps")
                        .Help("Env steps trained on since the run began (warm start and earlier processes included).")
                        .Register(registry)
                        .Add({});
  prometheus::BuildGauge()
      .Name("pse_learner_budget_steps")
      .Help("The env steps training ends at (0: none).")
      .Register(registry)
      .Add({})
      .Set(static_cast<double>(env_step_budget));
  auto& done = prometheus::BuildGauge()
                   .Name("pse_learner_done")
                   .Help("1 once training reached its budget: the final weights are published and checkpointed.")
                   .Register(registry)
                   .Add({});

  std::unique_ptr<LearnerGroup> group = LearnerGroup::Single();
  if (learners > 1) {
    LearnerGroupOptions options = LearnerGroupOptionsFromConfig(config);
    options.rank = rank;
    options.size = learners;
    if (!place.rendezvous_host.empty()) options.host = place.rendezvous_host;
    if (rendezvous_port > 0) options.port = rendezvous_port;
    spdlog::info("learner: rank {} of {} joining the learner group at {}:{}", rank, learners, options.host, options.port);
    group = LearnerGroup::Join(options);
  }
  // Unique per process, also in a container where every learner is PID 1: the
  // replay tells a restarted learner from its predecessor by this id.
  const std::string learner_id = "learner-" + std::to_string(rank) + "-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(std::random_device{}() % 1000000);
  BusBatches batches(ctx.bus(), learner_id,
                     config.mappo().batch() == proto::MappoConfig::FRESH);
  BusWeights weights(ctx.bus(), config.run_id());
  BusSymmetry symmetry(ctx.bus(), config);
  auto& imitating = prometheus::BuildGauge()
                        .Name("pse_learner_imitating")
                        .Help("1 while the learner imitates the task's demonstrator (mappo.warm_start), before version 0.")
                        .Register(registry)
                        .Add({});
  LearnerLoop loop(config, checkpoint_dir, &batches, &weights, &symmetry, group.get(),
                   [&](const WarmStartSummary& so_far) {
                     imitating.Set(so_far.iterations < config.mappo().warm_start().iterations() ? 1 : 0);
                     env_steps.Set(static_cast<double>(so_far.env_steps));
                   });
  if (group->distributed()) checksum.Set(loop.WeightsChecksum());
  iteration.Set(static_cast<double>(loop.version()));  // A resumed learner shows its version before the first update.
  std::string last_error;
  spdlog::info("learner: {} at version {}, checkpoints in {}", loop.resumed() ? "resumed" : "starting", loop.version(),
               checkpoint_dir);
  if (env_step_budget > 0) {
    spdlog::info("learner: training ends at {} env steps ({} so far)", env_step_budget, loop.env_steps());
  }
  env_steps.Set(static_cast<double>(loop.env_steps()));
  while (!ctx.stopping()) {
    if (env_step_budget > 0 && loop.env_steps() >= env_step_budget) {
      // The final checkpoint, tried until it is written: a learner that exited on a full disk would be
      // restarted from an older one, retrain to the budget and fail again, for as long as the run lasts.
      std::string finish_error;
      while (!ctx.stopping()) {
        try {
          loop.Finish();
          break;
        } catch (const GroupError&) {
          throw;
        } catch (const Error& e) {
          if (e.what() != finish_error) spdlog::error("learner: the final checkpoint failed: {} (trying again every 10 s)", e.what());
          finish_error = e.what();
          ctx.SleepFor(10000);
        }
      }
      if (ctx.stopping()) break;
      if (eval_every > 0) {  // The run ends with what a robot would run measured.
        evaluator.Wait();
        if (evaluated_version != static_cast<int64_t>(loop.version())) evaluate(loop.Snapshot());
      }
      done.Set(1);
      spdlog::info("learner: done at version {} after {} env steps; serving the final weights until stopped",
                   loop.version(), loop.env_steps());
      while (!ctx.stopping()) {
        loop.RepublishIfUnsent();  // The final weights are what actors and robots pull from now on.
        ctx.SleepFor(200);
      }
      break;
    }
    bool updated = false;
    try {
      updated = loop.RunIteration(milliseconds(500));
    } catch (const GroupError&) {
      throw;  // The group lost a rank: exit, and re-form from the newest checkpoint.
    } catch (const RequestRefused& e) {  // No retry mends a config the replay cannot serve: exit, saying why.
      throw Error(std::string(e.what()) + " (is this learner's config the replay's?)");
    } catch (const Error& e) {  // Anything else that failed this iteration: logged when it changes, tried again.
      if (e.what() != last_error) spdlog::error("learner: {} (trying again every second)", e.what());
      last_error = e.what();
      ctx.SleepFor(1000);
    }
    const LearnerLoopStats& s = loop.stats();
    rejected.Increment(static_cast<double>(s.batches_rejected - rejected_reported));
    rejected_reported = s.batches_rejected;
    skipped.Increment(static_cast<double>(s.skipped_steps - skipped_reported));
    skipped_reported = s.skipped_steps;
    // Before the update's gauges: a learner starved for batches shows it waits.
    wait_s.Increment(s.wait_seconds - wait_reported);
    prepare_s.Increment(s.prepare_seconds - prepare_reported);
    wait_reported = s.wait_seconds;
    prepare_reported = s.prepare_seconds;
    if (!updated) continue;
    // The checksum first and set next to the version, so a scrape sees the pair of one update.
    if (group->distributed()) checksum.Set(loop.WeightsChecksum());
    iteration.Set(static_cast<double>(loop.version()));
    if (loop.off_policy()) {
      loss.Add({{"term", "actor"}}).Set(s.last_offpolicy.actor_loss);
      loss.Add({{"term", "td"}}).Set(s.last_offpolicy.td_loss);
      loss.Add({{"term", "s_agent"}}).Set(s.last_offpolicy.consistency_agent);
      loss.Add({{"term", "s_joint"}}).Set(s.last_offpolicy.consistency_joint);
      if (s.last_update_seconds > 0) rate.Set(s.last_offpolicy.samples / s.last_update_seconds);
    } else {
      loss.Add({{"term", "policy"}}).Set(s.last_update.policy_loss);
      loss.Add({{"term", "value"}}).Set(s.last_update.value_loss);
      loss.Add({{"term", "entropy"}}).Set(s.last_update.entropy);
      loss.Add({{"term", "s_pi"}}).Set(s.last_update.consistency_policy);
      loss.Add({{"term", "s_v"}}).Set(s.last_update.consistency_value);
      if (s.last_update_seconds > 0) rate.Set(s.last_update.samples / s.last_update_seconds);
    }
    update_s.Set(s.last_update_seconds);
    env_steps.Set(static_cast<double>(loop.env_steps()));
    trained.Increment(static_cast<double>(s.trained_env_steps - trained_reported));
    trained_reported = s.trained_env_steps;
    updating_s.Increment(s.last_update_seconds);
    if (group->distributed()) collective_s.Set(group->collective_seconds());
    lambda.Add({{"schedule", "augment"}}).Set(s.lambda_augment);
    lambda.Add({{"schedule", "loss"}}).Set(s.lambda_loss);
    // Beside training, about a second per 10 formation-change episodes; one
    // still running when the next is due makes that one skipped, not queued.
    if (eval_every > 0 && loop.version() % eval_every == 0) {
      if (evaluator.Busy()) {
        spdlog::warn("learner: version {} not evaluated: the evaluation of an earlier one is still running",
                     loop.version());
      } else {
        evaluator.Start([&, snapshot = loop.Snapshot()] { evaluate(snapshot); });
      }
    }
  }
  spdlog::info("learner: stopping at version {}", loop.version());
}

}  // namespace pse::learner
