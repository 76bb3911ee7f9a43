#include "bench/learners_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/free_port.h"
#include "learner/learner_group.h"
#include "learner/mappo/mappo.h"
#include "nn/eigen_policy.h"
#include "rollout/rollout.h"

namespace pse::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

}  // namespace

std::string LearnersBenchResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  out << "{\"bench\": \"learners\", \"samples\": " << samples << ", \"m1_updates_per_s\": " << one_updates_per_s
      << ", \"m2_updates_per_s\": " << two_updates_per_s << ", \"m1_samples_per_s\": " << one_updates_per_s * samples
      << ", \"m2_samples_per_s\": " << two_updates_per_s * samples << ", \"speedup\": " << speedup
      << ", \"allreduce_share\": " << collective_share << ", \"allreduce_bytes_per_update\": " << allreduce_bytes
      << ", \"allreduces_per_update\": " << allreduces << "}";
  return out.str();
}

LearnersBenchResult RunLearnersBench(int rounds) {
  learner::SetLearnerThreads(1);
  proto::ExperimentConfig config;
  config.set_task(proto::NAVIGATION);
  config.set_algorithm(proto::MAPPO);
  rollout::RolloutCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 32, 1);
  const sim::TaskSpec spec = collector.spec();
  // Built serially: initialisation draws from LibTorch's process-wide generator.
  learner::MappoLearner one(config, spec);
  std::vector<std::unique_ptr<learner::MappoLearner>> ranks;
  for (int r = 0; r < 2; ++r) ranks.push_back(std::make_unique<learner::MappoLearner>(config, spec));
  for (auto* l : {&one, ranks[0].get(), ranks[1].get()}) l->set_forced_augmentation(1);
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  const rollout::RolloutBatch batch = collector.Collect(nn::EigenPolicy::FromSnapshot(one.Snapshot()), 50, rng, &stats);
  const symmetry::Lambdas lambdas = symmetry::Lambdas::Same(1, 1);

  LearnersBenchResult r;
  r.samples = batch.samples();
  double one_best = 1e30, two_best = 1e30, share = 0;
  const uint16_t port = FreeLoopbackPort();
  std::vector<std::string> failures(2);
  std::vector<double> rank_seconds(2), rank_collective(2);
  std::vector<uint64_t> rank_bytes(2);
  std::vector<std::unique_ptr<learner::LearnerGroup>> groups(2);
  {  // Both ranks join once; every round then times one iteration between two barriers.
    std::vector<std::thread> joins;
    for (int k = 0; k < 2; ++k) {
      joins.emplace_back([&, k] {
        try {
          learner::LearnerGroupOptions o;
          o.rank = k;
          o.size = 2;
          o.port = port;
          o.timeout = std::chrono::seconds(60);
          groups[static_cast<size_t>(k)] = learner::LearnerGroup::Join(o);
          ranks[static_cast<size_t>(k)]->set_group(groups[static_cast<size_t>(k)].get());
        } catch (const std::exception& e) {
          failures[static_cast<size_t>(k)] = e.what();
        }
      });
    }
    for (auto& t : joins) t.join();
    for (const auto& f : failures)
      if (!f.empty()) throw Error("bench learners: " + f);
  }
  std::vector<rollout::RolloutBatch> halves;
  for (int k = 0; k < 2; ++k) {
    const auto [first, end] = learner::RankShare(batch.envs, k, 2);
    halves.push_back(rollout::SelectEnvs(batch, static_cast<int>(first), static_cast<int>(end - first)));
  }
  for (int round = 0; round < rounds; ++round) {  // Interleaved; the best of each counts.
    std::mt19937_64 a = rng;
    auto start = Clock::now();
    one.Update(batch, lambdas, a);
    one_best = std::min(one_best, Seconds(start));
    std::vector<std::thread> threads;
    for (int k = 0; k < 2; ++k) {
      threads.emplace_back([&, k] {
        try {
          learner::LearnerGroup& g = *groups[static_cast<size_t>(k)];
          std::mt19937_64 b = rng;
          g.AllAgree(true);  // Start together.
          const double collective_before = g.collective_seconds();
          const uint64_t bytes_before = g.collective_bytes();
          const auto t0 = Clock::now();
          ranks[static_cast<size_t>(k)]->Update(halves[static_cast<size_t>(k)], lambdas, b);
          rank_seconds[static_cast<size_t>(k)] = Seconds(t0);
          rank_collective[static_cast<size_t>(k)] = g.collective_seconds() - collective_before;
          rank_bytes[static_cast<size_t>(k)] = g.collective_bytes() - bytes_before;
          g.AllAgree(true);
        } catch (const std::exception& e) {
          failures[static_cast<size_t>(k)] = e.what();
        }
      });
    }
    for (auto& t : threads) t.join();
    for (const auto& f : failures)
      if (!f.empty()) throw Error("bench learners: " + f);
    const double two = std::max(rank_seconds[0], rank_seconds[1]);
    if (two < two_best) {
      two_best = two;
      share = rank_collective[0] / rank_seconds[0];
    }
    std::printf("  round %d: one learner %.1f ms, two ranks %.1f ms per iteration (all-reduce %.0f %% of rank 0's)\n",
                round + 1, one_best * 1e3, two_best * 1e3, 100 * share);
    std::fflush(stdout);
  }
  r.one_updates_per_s = 1 / one_best;
  r.two_updates_per_s = 1 / two_best;
  r.speedup = one_best / two_best;
  r.collective_share = share;
  r.allreduce_bytes = rank_bytes[0];
  // One gradient all-reduce per minibatch step, plus the batch's shape check and three moment pools.
  r.allreduces = static_cast<int>(config.mappo().ppo_epochs() * config.mappo().num_minibatches()) + 4;
  return r;
}

}  // namespace pse::bench
