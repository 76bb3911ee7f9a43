#include "learner/warm_start.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "nn/torch_policy.h"
#include "rollout/rollout.h"
#include "sim/make_env.h"

namespace pse::learner {
namespace {

// Apart from every seed stream a run's own collectors use (seed + env index
// + n · 1000003): the demonstrations are episodes the run never sees again.
constexpr uint64_t kDemonstrationSeedOffset = 0x5157a27ull;

}  // namespace

WarmStartSummary WarmStart(const proto::ExperimentConfig& config, MappoLearner& learner, std::mt19937_64& rng,
                           const WarmStartProgress& progress) {
  WarmStartSummary summary;
  const proto::WarmStartConfig& warm = config.mappo().warm_start();
  if (warm.iterations() == 0) return summary;
  const auto start = std::chrono::steady_clock::now();
  rollout::RolloutCollector demonstrator(config.task(), sim::EnvOptionsFromConfig(config),
                                         static_cast<int>(config.env().num_envs()),
                                         config.seed() * 1000003u + kDemonstrationSeedOffset);
  const auto demonstrated = static_cast<uint32_t>(std::lround((1 - warm.learner_drives()) * warm.iterations()));
  rollout::EpisodeStats episodes;  // The demonstrator's own.
  for (uint32_t i = 0; i < warm.iterations(); ++i) {
    const int steps = static_cast<int>(config.mappo().rollout_steps());
    rollout::EpisodeStats driven;
    const rollout::RolloutBatch batch =
        i < demonstrated ? demonstrator.CollectDemonstration(steps, &episodes)
                         : demonstrator.CollectDemonstration(steps, &driven, nn::MakePolicy(learner.Snapshot()).get());
    const ImitationStats pass = learner.Imitate(batch, warm.epochs(), rng, warm.lr());
    if (i == 0) summary.first_action_loss = pass.action_loss;
    summary.last_action_loss = pass.action_loss;
    summary.last_value_loss = pass.value_loss;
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
                "%.1f, success %.2f) in %.1f s; imitation loss %.4f -> %.4f, value loss %.4f",
                s.iterations, s.learner_driven, static_cast<unsigned long long>(s.env_steps), s.demonstrator_return,
                s.demonstrator_success, s.seconds, s.first_action_loss, s.last_action_loss, s.last_value_loss);
  return text;
}

}  // namespace pse::learner
