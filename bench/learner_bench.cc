#include "bench/learner_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "learner/flat_adam.h"
#include "learner/offpolicy/episode_batch.h"
#include "learner/mappo/mappo.h"
#include "learner/offpolicy/offpolicy_learner.h"
#include "rollout/episodes.h"
#include "rollout/rollout.h"
#include "sim/task_specs.h"

namespace pse::bench {

std::string LearnerBenchResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  out << "{\"bench\": \"learner\", \"samples\": " << samples << ", \"samples_per_s\": " << baseline_samples_per_s
      << ", \"pse_samples_per_s\": " << pse_samples_per_s << ", \"pse_overhead\": " << pse_overhead;
  if (env_steps > 0) {
    out << ", \"pse_d4_overhead\": " << pse_d4_overhead << ", \"env_steps\": " << env_steps
        << ", \"baseline_ms\": " << baseline_ms << ", \"pse_ms\": " << pse_ms << ", \"pse_d4_ms\": " << pse_d4_ms
        << ", \"baseline_us_per_env_step\": " << 1e3 * baseline_ms / env_steps
        << ", \"pse_us_per_env_step\": " << 1e3 * pse_ms / env_steps
        << ", \"pse_d4_us_per_env_step\": " << 1e3 * pse_d4_ms / env_steps << ", \"pse_copies\": " << pse_copies
        << ", \"pse_d4_copies\": " << pse_d4_copies << ", \"pse_augment\": \"" << (pse_in_place ? "in_place" : "join")
        << "\", \"pse_one_element_overhead\": " << pse_one_element_overhead
        << ", \"pse_one_element_ms\": " << pse_one_element_ms << ", \"pse_one_element_copies\": " << pse_one_element_copies;
  }
  if (critic_thread_speedup > 0) out << ", \"critic_thread_speedup\": " << critic_thread_speedup;
  if (flat_adam_speedup > 0) {
    out << ", \"flat_adam_speedup\": " << flat_adam_speedup << ", \"adam_step_us\": " << adam_step_us
        << ", \"flat_adam_step_us\": " << flat_adam_step_us;
  }
  out << "}";
  return out.str();
}

namespace {

// Tensors of the snapshot's shapes whose name starts with `prefix`, each with a random gradient.
std::vector<torch::Tensor> TensorsLike(const proto::WeightsSnapshot& w, const std::string& prefix) {
  std::vector<torch::Tensor> out;
  for (const proto::NamedTensor& t : w.tensors()) {
    if (t.name().rfind(prefix, 0) != 0) continue;
    out.push_back(torch::randn(std::vector<int64_t>(t.shape().begin(), t.shape().end())).requires_grad_());
    out.back().mutable_grad() = torch::randn_like(out.back());
  }
  return out;
}

// Seconds per step of the actor's and the critic's optimisers of each kind, the best of `rounds` of 200 steps.
void TimeOptimisers(const proto::WeightsSnapshot& w, double lr, double eps, int rounds, LearnerBenchResult* r) {
  using Clock = std::chrono::steady_clock;
  const auto options = torch::optim::AdamOptions(lr).eps(eps);
  std::vector<std::unique_ptr<torch::optim::Adam>> adam, flat;
  for (const char* net : {"actor.", "critic."}) {
    adam.push_back(std::make_unique<torch::optim::Adam>(TensorsLike(w, net), options));
    flat.push_back(std::make_unique<learner::FlatAdam>(TensorsLike(w, net), options));
  }
  auto time = [&](std::vector<std::unique_ptr<torch::optim::Adam>>& optimisers) {
    constexpr int kSteps = 200;
    const auto start = Clock::now();
    for (int i = 0; i < kSteps; ++i)
      for (auto& o : optimisers) o->step();
    return std::chrono::duration<double>(Clock::now() - start).count() / kSteps;
  };
  time(adam);  // Each optimiser's state made.
  time(flat);
  double adam_best = 1e30, flat_best = 1e30;
  for (int round = 0; round < rounds; ++round) {
    adam_best = std::min(adam_best, time(adam));
    flat_best = std::min(flat_best, time(flat));
  }
  r->adam_step_us = adam_best * 1e6;
  r->flat_adam_step_us = flat_best * 1e6;
  r->flat_adam_speedup = adam_best / flat_best;
}

}  // namespace

LearnerBenchResult RunLearnerBench(const MappoBenchConfigs& configs, int rounds, int threads) {
  using Clock = std::chrono::steady_clock;
  learner::SetLearnerThreads(threads);
  const proto::ExperimentConfig& base_config = configs.baseline;
  rollout::RolloutCollector collector(base_config.task(), sim::EnvOptionsFromConfig(base_config),
                                      static_cast<int>(base_config.env().num_envs()), 1);
  learner::MappoLearner baseline(base_config, collector.spec()), pse(configs.pse, collector.spec()),
      pse_d4(configs.pse_d4, collector.spec());
  // The config's pse update with the critic's passes on the caller's thread.
  proto::ExperimentConfig serial_config = configs.pse;
  serial_config.mutable_mappo()->set_critic_thread(false);
  learner::MappoLearner pse_serial(serial_config, collector.spec());
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  const rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(baseline.Snapshot()),
                                                        static_cast<int>(base_config.mappo().rollout_steps()), rng, &stats);
  LearnerBenchResult r;
  r.samples = batch.samples();
  r.env_steps = batch.steps * batch.envs;
  r.pse_in_place = configs.pse.symmetry().augment() == proto::SymmetryConfig::IN_PLACE;
  double base_best = 1e30, pse_best = 1e30, d4_best = 1e30, serial_best = 1e30, one_best = 1e30;
  // Copies trained per update: the samples beyond the batch's own.
  auto time_update = [&](learner::MappoLearner& learner, const symmetry::Lambdas& lambdas, double* best, double* copies) {
    std::mt19937_64 same = rng;
    const auto start = Clock::now();
    const learner::UpdateStats s = learner.Update(batch, lambdas, same);
    *best = std::min(*best, std::chrono::duration<double>(Clock::now() - start).count());
    if (copies != nullptr) *copies = static_cast<double>(s.samples) / r.samples - 1;
  };
  const symmetry::Lambdas on = symmetry::Lambdas::Same(1, 1);
  // One element of the config's group alone in C1 (λ per element; its first).
  symmetry::Lambdas one = on;
  one.element_augment.assign(pse.elements().size(), 0.0);
  one.element_augment[0] = 1;
  one.element_loss = one.element_augment;
  one.augment = one.loss = 1.0 / static_cast<double>(one.element_augment.size());
  for (int round = 0; round < rounds; ++round) {  // Interleaved; the best of each counts.
    time_update(baseline, symmetry::Lambdas::Same(0, 0), &base_best, nullptr);
    time_update(pse, on, &pse_best, &r.pse_copies);
    time_update(pse_d4, on, &d4_best, &r.pse_d4_copies);
    time_update(pse_serial, on, &serial_best, nullptr);
    time_update(pse, one, &one_best, &r.pse_one_element_copies);
    std::printf("  round %d: per update (%u epochs, %d env steps) baseline %.1f ms, the config's pse %.1f ms (%.0f copies%s), "
                "pse-d4 %.1f ms (%.0f copies); the config's pse with the critic on the same thread %.1f ms; "
                "with one element alone in C1 %.1f ms (%.0f copies)\n",
                round + 1, base_config.mappo().ppo_epochs(), r.env_steps, base_best * 1e3, pse_best * 1e3, r.pse_copies, r.pse_in_place ? ", in place" : "",
                d4_best * 1e3, r.pse_d4_copies, serial_best * 1e3, one_best * 1e3, r.pse_one_element_copies);
    std::fflush(stdout);
  }
  r.baseline_samples_per_s = r.samples / base_best;
  r.pse_samples_per_s = r.samples / pse_best;
  r.pse_overhead = pse_best / base_best;
  r.pse_d4_overhead = d4_best / base_best;
  r.baseline_ms = base_best * 1e3;
  r.pse_ms = pse_best * 1e3;
  r.pse_d4_ms = d4_best * 1e3;
  r.critic_thread_speedup = serial_best / pse_best;
  r.pse_one_element_overhead = one_best / base_best;
  r.pse_one_element_ms = one_best * 1e3;
  TimeOptimisers(baseline.Snapshot(), base_config.mappo().actor_lr(), base_config.mappo().adam_eps(), rounds, &r);
  std::printf("  optimiser step of the actor and the critic: Adam %.1f us, FlatAdam %.1f us\n", r.adam_step_us,
              r.flat_adam_step_us);
  return r;
}

LearnerBenchResult RunOffPolicyLearnerBench(proto::Algorithm algorithm, int rounds, int threads) {
  using Clock = std::chrono::steady_clock;
  learner::SetLearnerThreads(threads);
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(algorithm);
  config.set_variant(proto::SE);
  rollout::EpisodeCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 32, 1);
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  const learner::EpisodeBatch batch =
      learner::BatchFromEpisodes(collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats), collector.spec());
  auto baseline = learner::MakeOffPolicyLearner(config, collector.spec());
  auto pse = learner::MakeOffPolicyLearner(config, collector.spec());
  pse->set_forced_augmentation(1);
  LearnerBenchResult r;
  r.samples = static_cast<int>(batch.mask.sum());
  double base_best = 1e30, pse_best = 1e30;
  for (int round = 0; round < rounds; ++round) {
    double base = 0, with = 0;
    for (int k = 0; k < 10; ++k) {  // Off-policy updates are short: time ten of each, interleaved.
      std::mt19937_64 a = rng, b = rng;
      auto start = Clock::now();
      baseline->Update(batch, symmetry::Lambdas::Same(0, 0), a);
      base += std::chrono::duration<double>(Clock::now() - start).count();
      start = Clock::now();
      pse->Update(batch, symmetry::Lambdas::Same(1, 1), b);
      with += std::chrono::duration<double>(Clock::now() - start).count();
    }
    base_best = std::min(base_best, base / 10);
    pse_best = std::min(pse_best, with / 10);
    std::printf("  round %d: baseline %.2f ms, pse %.2f ms per %s update\n", round + 1, base_best * 1e3, pse_best * 1e3,
                proto::Algorithm_Name(algorithm).c_str());
    std::fflush(stdout);
  }
  r.baseline_samples_per_s = r.samples / base_best;
  r.pse_samples_per_s = r.samples / pse_best;
  r.pse_overhead = pse_best / base_best;
  return r;
}

}  // namespace pse::bench
