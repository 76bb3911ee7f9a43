#include "train/trainer.h"

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/random_text.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "train/train_log.h"
#include "learner/mappo/mappo.h"
#include "learner/mappo/warm_start.h"
#include "train/offpolicy_trainer.h"
#include "rollout/policy_eval.h"
#include "rollout/rollout.h"
#include "nn/torch_policy.h"
#include "sim/make_env.h"

namespace pse::train {

// What the trainers compose from the learners.
using learner::MappoLearner;
using learner::SetLearnerThreads;
using learner::UpdateStats;
using learner::WriteCheckpoint;
namespace fs = std::filesystem;

const char* const kTrainCsvHeader =
    "iteration,env_steps,episodes,mean_return,D,lambda_augment,lambda_loss,augmented,policy_loss,value_loss,"
    "entropy,s_pi,s_v,approx_kl,clip_fraction,eval_return,eval_success,eval_risky,steps_per_s,wall_s,"
    "mean_return_per_agent";

namespace {
using Clock = std::chrono::steady_clock;

// "success 0.98 risky 0.004" (risky where the task defines it).
std::string ModeText(const rollout::EvalResult& e) {
  char text[64];
  std::snprintf(text, sizeof(text), "success %.2f", e.success_rate);
  std::string out = text;
  if (e.defines_risky) {
    std::snprintf(text, sizeof(text), " risky %.3f", e.risky_state_rate);
    out += text;
  }
  return out;
}

}  // namespace

double RandomPolicyReturn(const proto::ExperimentConfig& config, int episodes) {
  rollout::EvalOptions options;
  options.episodes = std::max(1, episodes);
  options.seed = config.seed() * 1000003u;  // Seeds share no episode.
  return rollout::EvaluateRandomPolicy(config.task(), sim::EnvOptionsFromConfig(config), options).mean_return;
}

TrainSummary Train(const TrainOptions& options, SymmetrySource& symmetry) {
  const proto::ExperimentConfig& config = options.config;
  if (config.algorithm() != proto::MAPPO) return TrainOffPolicy(options, symmetry);
  const fs::path out(options.out_dir), ckpt_dir = out / "checkpoints", csv_path = out / "train.csv";
  std::error_code ec;
  fs::create_directories(ckpt_dir, ec);
  if (ec) throw Error("train: cannot create " + ckpt_dir.string() + ": " + ec.message());
  SetLearnerThreads(options.threads);

  const proto::MappoConfig& mappo = config.mappo();
  rollout::RolloutCollector collector(config.task(), sim::EnvOptionsFromConfig(config), static_cast<int>(config.env().num_envs()),
                             config.seed());
  MappoLearner learner(config, collector.spec());
  std::mt19937_64 rng(config.seed() * 7919u + 1);
  uint64_t env_steps = 0, episodes = 0;
  std::deque<double> recent;

  if (options.resume) {
    std::string path;
    const proto::Checkpoint c = ReadResumeCheckpoint(ckpt_dir.string(), &path, &rng, &env_steps, &episodes, &recent);
    learner.Load(c);
    collector.Restore(c);
    if (!symmetry.Restore(c) && !options.quiet) {
      std::printf("[train] the checkpoint carries no D window (written before pse train followed D online): "
                  "D restarts from this run's rollouts\n");
    }
    if (!options.quiet) std::printf("[train] resumed from %s: iteration %llu, %llu env steps\n", path.c_str(),
                                    static_cast<unsigned long long>(learner.iteration()),
                                    static_cast<unsigned long long>(env_steps));
  }
  std::ofstream csv = OpenRunCsv(csv_path.string(), kTrainCsvHeader, options.resume, learner.iteration());
  const symmetry::ScheduleParams schedule = symmetry::ScheduleFromConfig(config);
  double d = symmetry.D();
  std::vector<double> d_per_element = symmetry.DPerElement();
  // pse train acts and learns in turn: while it acts the learner's core is
  // free, so half the environments step there (the same batches).
  collector.set_two_lanes(true);
  collector.set_record_sim_states(symmetry.wants_rollouts(), static_cast<int>(config.symmetry().horizon()));
  PrintRunHeader(config,
                 std::to_string(config.env().num_envs()) + " envs × " + std::to_string(mappo.rollout_steps()) +
                     " steps per iteration",
                 symmetry.Describe(), d, d_per_element, learner.elements(), schedule.per_element);
  // From here: a warm start's time and steps are the run's.
  const auto start = Clock::now();
  auto last_print = start - std::chrono::hours(1);
  const uint64_t start_steps = env_steps;
  if (!options.resume && config.mappo().warm_start().iterations() > 0) {
    if (!options.quiet) {
      std::printf("[train] imitating the task's demonstrator for %u iterations before PPO (mappo.warm_start)\n",
                  config.mappo().warm_start().iterations());
      std::fflush(stdout);
    }
    auto progress = [&](const learner::WarmStartSummary& so_far) {
      if (options.quiet || std::chrono::duration<double>(Clock::now() - last_print).count() < options.progress_period_s) return;
      last_print = Clock::now();
      std::printf("[train] warm start %u/%u | %llu steps | imitation loss %.4f | %.0f s\n", so_far.iterations,
                  config.mappo().warm_start().iterations(), static_cast<unsigned long long>(so_far.env_steps),
                  so_far.last_action_loss, so_far.seconds);
      std::fflush(stdout);
    };
    const learner::WarmStartSummary warm = learner::WarmStart(config, learner, rng, progress);
    env_steps += warm.env_steps;  // Steps taken, though not by the learner's policy: they are in the budget.
    if (!options.quiet) std::printf("[train] %s\n", learner::DescribeWarmStart(warm).c_str());
  }
  double update_seconds = 0;
  uint64_t update_samples = 0;
  uint64_t skipped_steps = 0;  // Optimiser steps the learner skipped (non-finite gradients).
  const uint64_t per_iteration = uint64_t(mappo.rollout_steps()) * config.env().num_envs();
  const uint32_t eval_every = config.eval().every_iterations();
  std::string last_eval;  // For the progress line.
  auto save_checkpoint = [&] {
    proto::Checkpoint c;
    learner.Save(&c);
    collector.Save(&c);
    symmetry.Save(&c);
    FillTrainerState(config, RandomStateText(rng), env_steps, episodes, recent, &c);
    WriteCheckpoint(ckpt_dir.string(), learner.iteration(), c);
  };
  const uint64_t first_iteration = learner.iteration();
  while (env_steps < config.total_env_steps()) {
    const std::unique_ptr<nn::Policy> policy = nn::MakePolicy(learner.Snapshot());
    rollout::EpisodeStats ep;
    const rollout::RolloutBatch batch = collector.Collect(*policy, static_cast<int>(mappo.rollout_steps()), rng, &ep);
    if (symmetry.wants_rollouts()) {  // D where this policy goes, as pse up's quantifier measures it.
      symmetry.Observe(batch);
      d = symmetry.D();
      d_per_element = symmetry.DPerElement();
    }
    const symmetry::Lambdas lambdas = symmetry::ComputeElementLambdas(schedule, d, d_per_element, learner.iteration());
    const auto update_start = Clock::now();
    const UpdateStats u = learner.Update(batch, lambdas, rng);
    update_seconds += std::chrono::duration<double>(Clock::now() - update_start).count();
    update_samples += static_cast<uint64_t>(u.samples);
    if (u.skipped_steps > 0 && skipped_steps == 0) {
      std::fprintf(stderr, "[train] warning: update %llu skipped %d optimiser steps whose gradient was not finite "
                   "(the weights kept; learning rates too large for this task?)\n",
                   static_cast<unsigned long long>(learner.iteration()), u.skipped_steps);
    }
    skipped_steps += static_cast<uint64_t>(u.skipped_steps);
    env_steps += per_iteration;
    episodes += ep.returns.size();
    for (double r : ep.returns) PushReturn(r, &recent);
    const std::optional<double> mean_return = WindowMean(recent);
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    const double rate = (env_steps - start_steps) / std::max(wall, 1e-9);
    const bool last = env_steps >= config.total_env_steps();
    std::string eval_fields = ",,";  // Empty between evaluations.
    if (eval_every > 0 && (learner.iteration() % eval_every == 0 || last)) {
      const rollout::EvalResult e = rollout::EvaluateModeDuringTraining(*nn::MakePolicy(learner.Snapshot()), config);
      eval_fields = rollout::EvalCsvFields(e);
      last_eval = " | mode: " + ModeText(e);
    }
    csv << learner.iteration() << ',' << env_steps << ',' << episodes << ',' << ReturnCell(mean_return) << ',' << d << ','
        << lambdas.augment << ',' << lambdas.loss << ',' << (u.augmented ? 1 : 0) << ',' << u.policy_loss << ','
        << u.value_loss << ',' << u.entropy << ',' << u.consistency_policy << ',' << u.consistency_value << ','
        << u.approx_kl << ',' << u.clip_fraction << ',' << eval_fields << ',' << rate << ',' << wall << ','
        << ReturnCell(mean_return, collector.spec().num_agents) << '\n';
    csv.flush();

    if (learner.iteration() % std::max(1u, config.services().checkpoint_every()) == 0 || last) save_checkpoint();
    if (!options.quiet && (last || std::chrono::duration<double>(Clock::now() - last_print).count() >= options.progress_period_s)) {
      last_print = Clock::now();
      const double eta = (config.total_env_steps() - std::min(env_steps, config.total_env_steps())) / std::max(rate, 1e-9);
      std::printf("[train] it %llu | %llu steps | %.0f steps/s | return %s | D %.3f λ1 %.3f λ2 %.3f%s | "
                  "pi %.4f v %.4f ent %.3f Sπ %.4f SV %.4f%s | ETA %s\n",
                  static_cast<unsigned long long>(learner.iteration()), static_cast<unsigned long long>(env_steps),
                  rate, ReturnText(mean_return).c_str(), d, lambdas.augment, lambdas.loss, u.augmented ? " (aug)" : "", u.policy_loss,
                  u.value_loss, u.entropy, u.consistency_policy, u.consistency_value, last_eval.c_str(),
                  FormatDuration(eta).c_str());
      std::fflush(stdout);
    }
  }
  if (learner.iteration() == first_iteration && env_steps > start_steps) {
    // The warm start used the whole budget: the imitated weights are the run's, measured and kept
    // (one train.csv row without update statistics).
    std::string eval_fields = ",,";
    if (eval_every > 0) {
      const rollout::EvalResult e = rollout::EvaluateModeDuringTraining(*nn::MakePolicy(learner.Snapshot()), config);
      eval_fields = rollout::EvalCsvFields(e);
      if (!options.quiet) {
        std::printf("[train] the warm start used the budget: its weights are the run's (mode: %s)\n", ModeText(e).c_str());
      }
    }
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    csv << learner.iteration() << ',' << env_steps << ',' << episodes << ",,,,,,,,,,,,," << eval_fields << ','
        << (env_steps - start_steps) / std::max(wall, 1e-9) << ',' << wall << ",\n";
    csv.flush();
    save_checkpoint();
  }
  TrainSummary summary;
  summary.env_steps = env_steps;
  summary.iterations = learner.iteration();
  summary.episodes = episodes;
  summary.mean_return = WindowMean(recent);
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  summary.env_seconds = collector.timing().env_seconds;
  summary.inference_seconds = collector.timing().inference_seconds;
  summary.update_seconds = update_seconds;
  summary.update_samples = update_samples;
  summary.csv_path = csv_path.string();
  return summary;
}

}  // namespace pse::train
