#include "learner/mappo/warm_start.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <vector>

#include "core/worker_thread.h"
#include "nn/torch_policy.h"
#include "rollout/rollout.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

// Apart from every seed stream a run's own collectors use (seed + env index
// + n · 1000003): the demonstrations are episodes the run never sees again.
constexpr uint64_t kDemonstrationSeedOffset = 0x5157a27ull;
// warm_start.terrains' further worlds: terrain seeds this far apart.
constexpr uint64_t kTerrainSeedStride = 1000;

}  // namespace

WarmStartSummary WarmStart(const proto::ExperimentConfig& config, MappoLearner& learner, std::mt19937_64& rng,
                           const WarmStartProgress& progress) {
  WarmStartSummary summary;
  const proto::WarmStartConfig& warm = config.mappo().warm_start();
  if (warm.iterations() == 0) return summary;
  const auto start = std::chrono::steady_clock::now();
  // One collector per terrain; iteration i steps terrain i mod terrains.
  std::vector<std::unique_ptr<rollout::RolloutCollector>> terrains;
  for (uint32_t k = 0; k < std::max(1u, warm.terrains()); ++k) {
    sim::EnvOptions options = sim::EnvOptionsFromConfig(config);
    options.terrain_seed += kTerrainSeedStride * k;
    terrains.push_back(std::make_unique<rollout::RolloutCollector>(
        config.task(), options, static_cast<int>(config.env().num_envs()),
        config.seed() * 1000003u + kDemonstrationSeedOffset + 7919u * k));
    // Bullet's stepping is most of a demonstration; the learner-driven ones
    // are stepped while the learner waits, on a core that would idle.
    terrains.back()->set_two_lanes(true);
  }
  auto demonstrator = [&](uint32_t i) -> rollout::RolloutCollector& { return *terrains[i % terrains.size()]; };
  const auto demonstrated = static_cast<uint32_t>(std::lround((1 - warm.learner_drives()) * warm.iterations()));
  const int steps = static_cast<int>(config.mappo().rollout_steps());
  rollout::EpisodeStats episodes;  // The demonstrator's own.
  // Stepping time into `seconds`: the stepper thread's own, added to the
  // summary by this thread once it has waited for it.
  auto timed = [](double* seconds, auto&& collect) {
    const auto begin = std::chrono::steady_clock::now();
    rollout::RolloutBatch batch = collect();
    *seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    return batch;
  };
  // The demonstrator's batches do not depend on the learner: the next one is
  // stepped on a thread of its own while the learner imitates this one (the
  // same batches, in the same order, as stepped one after the other). The
  // learner-driven ones need the learner's weights: stepped in turn with the
  // newest, or (overlap_driven) beside the learner with the weights from
  // before its last pass.
  WorkerThread stepper;
  rollout::RolloutBatch next;
  double next_seconds = 0;
  rollout::EpisodeStats driven;  // The learner's, while it drives.
  auto step = [&](uint32_t i, std::shared_ptr<const nn::Policy> driver) {
    next_seconds = 0;
    next = timed(&next_seconds, [&] {
      return driver ? demonstrator(i).CollectDemonstration(steps, &driven, driver.get())
                    : demonstrator(i).CollectDemonstration(steps, &episodes);
    });
  };
  auto stepped_beside = [&](uint32_t i) { return i < demonstrated || (warm.overlap_driven() && i > demonstrated); };
  if (demonstrated > 0) step(0, nullptr);
  for (uint32_t i = 0; i < warm.iterations(); ++i) {
    rollout::RolloutBatch batch;
    if (stepped_beside(i)) {
      stepper.Wait();
      batch = std::move(next);
      summary.collect_seconds += next_seconds;
    } else {
      batch = timed(&summary.collect_seconds, [&] {
        return demonstrator(i).CollectDemonstration(steps, &driven, nn::MakePolicy(learner.Snapshot()).get());
      });
    }
    if (i + 1 < warm.iterations() && stepped_beside(i + 1)) {
      std::shared_ptr<const nn::Policy> driver;
      if (i + 1 >= demonstrated) driver = nn::MakePolicy(learner.Snapshot());
      stepper.Start([&step, i, driver] { step(i + 1, driver); });
    }
    const ImitationStats pass = learner.Imitate(batch, warm.epochs(), rng, warm.lr());
    if (i == 0) summary.first_action_loss = pass.action_loss;
    summary.last_action_loss = pass.action_loss;
    summary.last_value_loss = pass.value_loss;
    summary.skipped_steps += static_cast<uint64_t>(pass.skipped_steps);
    summary.env_steps += static_cast<uint64_t>(batch.steps) * static_cast<uint64_t>(batch.envs);
    ++summary.iterations;
    if (i >= demonstrated) ++summary.learner_driven;
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress(summary);
  }
  const double n = static_cast<double>(std::max<size_t>(1, episodes.returns.size()));
  summary.demonstrator_return = std::accumulate(episodes.returns.begin(), episodes.returns.end(), 0.0) / n;
  summary.demonstrator_success = std::accumulate(episodes.success.begin(), episodes.success.end(), 0.0) / n;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string DescribeWarmStart(const WarmStartSummary& s) {
  char text[256];
  std::snprintf(text, sizeof(text),
                "warm start: %u iterations (the last %u driven by the learner), %llu steps (the demonstrator's return "
                "%.1f, success %.2f) in %.1f s (%.1f s of it stepping them); imitation loss %.4f -> %.4f, value loss %.4f",
                s.iterations, s.learner_driven, static_cast<unsigned long long>(s.env_steps), s.demonstrator_return,
                s.demonstrator_success, s.seconds, s.collect_seconds, s.first_action_loss, s.last_action_loss, s.last_value_loss);
  std::string description = text;
  if (s.skipped_steps > 0) {
    description += "; " + std::to_string(s.skipped_steps) + " steps skipped (a gradient that was not finite)";
  }
  return description;
}

}  // namespace pse::learner
