#include "bench/replay_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <limits>
#include <random>
#include <sstream>

#include "replay/offpolicy_table.h"
#include "rollout/episodes.h"

namespace pse::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr size_t kBatch = 32;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

std::string ReplayBenchResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  const double mb = episode_bytes / 1e6;
  out << "{\"bench\": \"replay\", \"episodes\": " << episodes << ", \"episode_bytes\": " << episode_bytes
      << ", \"insert_episodes_per_s\": " << insert_per_s << ", \"insert_mb_per_s\": " << insert_per_s * mb
      << ", \"plain_insert_episodes_per_s\": " << plain_insert_per_s << ", \"insert_ratio\": " << insert_ratio()
      << ", \"sample_episodes_per_s\": " << sample_per_s << ", \"sample_mb_per_s\": " << sample_per_s * mb
      << ", \"plain_sample_episodes_per_s\": " << plain_sample_per_s << ", \"sample_ratio\": " << sample_ratio() << "}";
  return out.str();
}

ReplayBenchResult RunReplayBench(int episodes, int rounds) {
  // Real navigation episodes, as actors send them.
  rollout::EpisodeCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 16, 1);
  std::mt19937_64 rng(3);
  std::vector<proto::TrajectoryChunk> source;
  rollout::EpisodeStats stats;
  while (static_cast<int>(source.size()) < episodes) {
    for (auto& e : collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats)) source.push_back(std::move(e));
  }
  source.resize(static_cast<size_t>(episodes));
  ReplayBenchResult r;
  r.episodes = episodes;
  for (const auto& e : source) r.episode_bytes += static_cast<double>(e.ByteSizeLong()) / episodes;
  const size_t capacity = source.size() / 2;  // Half the inserts evict.
  const int sample_batches = std::max(1, episodes / 4);
  double insert = 1e30, plain_insert = 1e30, sample = 1e30, plain_sample = 1e30;
  for (int round = 0; round < rounds; ++round) {  // Interleaved; the best of each counts.
    replay::RateLimiterOptions limiter;
    limiter.samples_per_insert = double(kBatch);
    limiter.tolerance = std::numeric_limits<double>::max() / 4;
    limiter.min_size = kBatch;
    replay::OffPolicyTable table(capacity, limiter, 7, /*max_bytes=*/size_t(1) << 30);
    auto start = Clock::now();
    for (const auto& e : source) table.Insert(e, std::chrono::milliseconds(0));
    insert = std::min(insert, Since(start));
    start = Clock::now();
    size_t sampled = 0;
    for (int b = 0; b < sample_batches; ++b) sampled += table.Sample(kBatch, std::chrono::milliseconds(0))->size();
    sample = std::min(sample, Since(start));

    std::deque<proto::TrajectoryChunk> plain;
    start = Clock::now();
    for (const auto& e : source) {
      plain.push_back(e);
      if (plain.size() > capacity) plain.pop_front();
    }
    plain_insert = std::min(plain_insert, Since(start));
    std::mt19937_64 pick_rng(7);
    start = Clock::now();
    size_t plain_sampled = 0;
    for (int b = 0; b < sample_batches; ++b) {
      std::uniform_int_distribution<size_t> pick(0, plain.size() - 1);
      std::vector<proto::TrajectoryChunk> batch;
      batch.reserve(kBatch);
      for (size_t i = 0; i < kBatch; ++i) batch.push_back(plain[pick(pick_rng)]);
      plain_sampled += batch.size();
    }
    plain_sample = std::min(plain_sample, Since(start));
    if (sampled != plain_sampled) std::printf("  (sampled %zu against %zu)\n", sampled, plain_sampled);
    std::printf("  round %d: insert %.1f ms (plain %.1f), sample %.1f ms (plain %.1f) for %d episodes, %d batches\n",
                round + 1, insert * 1e3, plain_insert * 1e3, sample * 1e3, plain_sample * 1e3, episodes, sample_batches);
    std::fflush(stdout);
  }
  r.insert_per_s = episodes / insert;
  r.plain_insert_per_s = episodes / plain_insert;
  r.sample_per_s = sample_batches * double(kBatch) / sample;
  r.plain_sample_per_s = sample_batches * double(kBatch) / plain_sample;
  return r;
}

}  // namespace pse::bench
