#include "train/offpolicy_trainer.h"

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "core/random_text.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "learner/offpolicy/episode_batch.h"
#include "learner/mappo/mappo.h"
#include "learner/offpolicy/offpolicy_learner.h"
#include "train/train_log.h"
#include "nn/eigen_policy.h"
#include "replay/offpolicy_table.h"
#include "rollout/episodes.h"
#include "sim/make_env.h"

namespace pse::train {

// What the trainers compose from the learners.
using learner::BatchFromEpisodes;
using learner::MakeOffPolicyLearner;
using learner::OffPolicyLearner;
using learner::OffPolicyStats;
using learner::SetLearnerThreads;
using learner::WriteCheckpoint;
namespace fs = std::filesystem;

const char* const kOffPolicyCsvHeader =
    "iteration,env_steps,episodes,mean_return,D,lambda_augment,lambda_loss,augmented,actor_loss,td_loss,"
    "epsilon,s_agent,s_joint,q_mean,updates,steps_per_s,wall_s,mean_return_per_agent";

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

TrainSummary TrainOffPolicy(const TrainOptions& options, SymmetrySource& symmetry) {
  const proto::ExperimentConfig& config = options.config;
  const proto::OffPolicyConfig& op = config.off_policy();
  const fs::path out(options.out_dir), ckpt_dir = out / "checkpoints", csv_path = out / "train.csv";
  std::error_code ec;
  fs::create_directories(ckpt_dir, ec);
  if (ec) throw Error("train: cannot create " + ckpt_dir.string() + ": " + ec.message());
  SetLearnerThreads(options.threads);

  const int envs = static_cast<int>(config.env().num_envs());
  rollout::EpisodeCollector collector(config.task(), sim::EnvOptionsFromConfig(config), envs, config.seed());
  const std::unique_ptr<OffPolicyLearner> learner = MakeOffPolicyLearner(config, collector.spec());
  const size_t batch_size = std::max(1u, op.batch_episodes());
  // One process, one loop: the limiter only has to let every update sample.
  replay::RateLimiterOptions limiter;
  limiter.samples_per_insert = double(batch_size);
  limiter.tolerance = std::numeric_limits<double>::max() / 4;
  limiter.min_size = batch_size;
  replay::OffPolicyTable table(std::max<size_t>(op.buffer_episodes(), batch_size), limiter, config.seed() * 6151u + 3);
  std::mt19937_64 rng(config.seed() * 7919u + 1);
  uint64_t env_steps = 0, episodes = 0, rounds = 0;
  std::deque<double> recent;

  if (options.resume) {
    std::string path;
    const proto::Checkpoint c = ReadResumeCheckpoint(ckpt_dir.string(), &path, &rng, &env_steps, &episodes, &recent);
    learner->Load(c);
    collector.Restore(c);
    rounds = episodes / static_cast<uint64_t>(envs);
    if (!options.quiet) std::printf("[train] resumed from %s: round %llu, %llu env steps (the replay table starts empty)\n",
                                    path.c_str(), static_cast<unsigned long long>(rounds),
                                    static_cast<unsigned long long>(env_steps));
  }
  std::ofstream csv = OpenRunCsv(csv_path.string(), kOffPolicyCsvHeader, options.resume, rounds);

  const symmetry::ScheduleParams schedule = symmetry::ScheduleFromConfig(config);
  const double d = symmetry.D();
  const std::vector<double> d_per_element = symmetry.DPerElement();
  PrintRunHeader(config,
                 std::to_string(envs) + " envs × 1 episode per round, one update per episode on " +
                     std::to_string(batch_size) + " sampled episodes",
                 symmetry.Describe(), d, d_per_element, learner->elements(), schedule.per_element);

  const auto start = Clock::now();
  auto last_print = start - std::chrono::hours(1);
  const uint64_t start_steps = env_steps;
  double update_seconds = 0, env_seconds = 0;
  uint64_t update_samples = 0;
  while (env_steps < config.total_env_steps()) {
    const rollout::Exploration exploration =
        episodes < op.random_episodes() ? rollout::Exploration::Uniform() : learner->ExplorationAt(env_steps);
    const nn::EigenPolicy policy = nn::EigenPolicy::FromSnapshot(learner->Snapshot());
    rollout::EpisodeStats ep;
    const auto collect_start = Clock::now();
    std::vector<proto::TrajectoryChunk> chunks = collector.Collect(&policy, exploration, rng, &ep);
    env_seconds += std::chrono::duration<double>(Clock::now() - collect_start).count();
    for (auto& chunk : chunks) table.Insert(std::move(chunk), std::chrono::milliseconds(0));
    env_steps += static_cast<uint64_t>(ep.steps);
    episodes += ep.returns.size();
    for (double r : ep.returns) PushReturn(r, &recent);
    const symmetry::Lambdas lambdas = symmetry::ComputeElementLambdas(schedule, d, d_per_element, rounds);
    ++rounds;

    OffPolicyStats mean;  // Over this round's updates.
    int updates = 0, augmented = 0;
    if (table.size() >= batch_size) {
      const auto update_start = Clock::now();
      for (size_t u = 0; u < chunks.size(); ++u) {
        const auto sampled = table.Sample(batch_size, std::chrono::milliseconds(0));
        if (!sampled) break;
        const OffPolicyStats s = learner->Update(BatchFromEpisodes(*sampled, collector.spec()), lambdas, rng);
        mean.actor_loss += s.actor_loss;
        mean.td_loss += s.td_loss;
        mean.consistency_agent += s.consistency_agent;
        mean.consistency_joint += s.consistency_joint;
        mean.q_mean += s.q_mean;
        augmented += s.augmented ? 1 : 0;
        update_samples += static_cast<uint64_t>(s.samples);
        ++updates;
      }
      update_seconds += std::chrono::duration<double>(Clock::now() - update_start).count();
      for (double* v : {&mean.actor_loss, &mean.td_loss, &mean.consistency_agent, &mean.consistency_joint, &mean.q_mean}) {
        *v /= std::max(1, updates);
      }
    }
    const std::optional<double> mean_return = WindowMean(recent);
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const double rate = (env_steps - start_steps) / std::max(wall, 1e-9);
    csv << rounds << ',' << env_steps << ',' << episodes << ',' << ReturnCell(mean_return) << ',' << d << ',' << lambdas.augment
        << ',' << lambdas.loss << ',' << augmented << ',' << mean.actor_loss << ',' << mean.td_loss << ','
        << exploration.epsilon << ',' << mean.consistency_agent << ',' << mean.consistency_joint << ',' << mean.q_mean
        << ',' << learner->updates() << ',' << rate << ',' << wall << ',' << ReturnCell(mean_return, collector.spec().num_agents)
        << '\n';
    csv.flush();

    const bool last = env_steps >= config.total_env_steps();
    if (rounds % std::max(1u, config.services().checkpoint_every()) == 0 || last) {
      proto::Checkpoint c;
      learner->Save(&c);
      collector.Save(&c);
      FillTrainerState(config, RandomStateText(rng), env_steps, episodes, recent, &c);
      WriteCheckpoint(ckpt_dir.string(), rounds, c);
    }
    if (!options.quiet && (last || std::chrono::duration<double>(Clock::now() - last_print).count() >= options.progress_period_s)) {
      last_print = Clock::now();
      const double eta = (config.total_env_steps() - std::min(env_steps, config.total_env_steps())) / std::max(rate, 1e-9);
      std::printf("[train] round %llu | %llu steps | %.0f steps/s | return %s | ε %.3f | D %.3f λ1 %.3f λ2 %.3f | "
                  "td %.4f q %.2f S_agent %.4f S_joint %.4f | %llu updates | ETA %s\n",
                  static_cast<unsigned long long>(rounds), static_cast<unsigned long long>(env_steps), rate, ReturnText(mean_return).c_str(),
                  exploration.epsilon, d, lambdas.augment, lambdas.loss, mean.td_loss, mean.q_mean,
                  mean.consistency_agent, mean.consistency_joint, static_cast<unsigned long long>(learner->updates()),
                  FormatDuration(eta).c_str());
      std::fflush(stdout);
    }
  }
  TrainSummary summary;
  summary.env_steps = env_steps;
  summary.iterations = rounds;
  summary.episodes = episodes;
  summary.mean_return = WindowMean(recent);
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  summary.env_seconds = env_seconds;
  summary.update_seconds = update_seconds;
  summary.update_samples = update_samples;
  summary.csv_path = csv_path.string();
  return summary;
}

}  // namespace pse::train
