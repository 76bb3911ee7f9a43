#include "bench/learner_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "learner/offpolicy/episode_batch.h"
#include "learner/mappo/mappo.h"
#include "learner/offpolicy/offpolicy_learner.h"
#include "rollout/episodes.h"
#include "rollout/rollout.h"

namespace pse::bench {

std::string LearnerBenchResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  out << "{\"bench\": \"learner\", \"samples\": " << samples << ", \"samples_per_s\": " << baseline_samples_per_s
      << ", \"pse_samples_per_s\": " << pse_samples_per_s << ", \"pse_overhead\": " << pse_overhead;
  if (critic_thread_speedup > 0) out << ", \"critic_thread_speedup\": " << critic_thread_speedup;
  out << "}";
  return out.str();
}

LearnerBenchResult RunLearnerBench(int rounds, int threads) {
  using Clock = std::chrono::steady_clock;
  learner::SetLearnerThreads(threads);
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(proto::MAPPO);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 32, 1);
  learner::MappoLearner baseline(config, collector.spec()), pse(config, collector.spec());
  pse.set_forced_augmentation(1);  // Augmentation fires every time.
  // The same pse update with the critic's passes on the caller's thread.
  proto::ExperimentConfig serial_config = config;
  serial_config.mutable_mappo()->set_critic_thread(false);
  learner::MappoLearner pse_serial(serial_config, collector.spec());
  pse_serial.set_forced_augmentation(1);
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  // One batch, the shape of the navigation config: 32 envs × 50 steps × 3 agents.
  const rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(baseline.Snapshot()), 50, rng, &stats);
  LearnerBenchResult r;
  r.samples = batch.samples();
  double base_best = 1e30, pse_best = 1e30, serial_best = 1e30;
  auto time_update = [&](learner::MappoLearner& learner, const symmetry::Lambdas& lambdas, double* best) {
    std::mt19937_64 same = rng;
    const auto start = Clock::now();
    learner.Update(batch, lambdas, same);
    *best = std::min(*best, std::chrono::duration<double>(Clock::now() - start).count());
  };
  for (int round = 0; round < rounds; ++round) {  // Interleaved; the best of each counts.
    time_update(baseline, symmetry::Lambdas::Same(0, 0), &base_best);
    time_update(pse, symmetry::Lambdas::Same(1, 1), &pse_best);
    time_update(pse_serial, symmetry::Lambdas::Same(1, 1), &serial_best);
    std::printf("  round %d: baseline %.1f ms, pse %.1f ms per update (%u epochs); pse with the critic on the same thread %.1f ms\n",
                round + 1, base_best * 1e3, pse_best * 1e3, config.mappo().ppo_epochs(), serial_best * 1e3);
    std::fflush(stdout);
  }
  r.baseline_samples_per_s = r.samples / base_best;
  r.pse_samples_per_s = r.samples / pse_best;
  r.pse_overhead = pse_best / base_best;
  r.critic_thread_speedup = serial_best / pse_best;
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
