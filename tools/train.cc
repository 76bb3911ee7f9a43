// pse train: synchronous single-process training, MAPPO or QMIX (+PSE) (train/trainer.h).
#include <cstdio>
#include <optional>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "train/trainer.h"
#include "tools/commands.h"
#include "tools/variants.h"

namespace pse::tools {

int Train(const Args& args) {
  Flags flags("pse train",
              "Trains the config's algorithm with the chosen symmetry variant in one process.\n"
              "MAPPO: a vector of environments (env.num_envs) stepped with the Eigen policy, then\n"
              "one update per iteration. QMIX (configs/navigation_qmix.pbtxt): rounds of one\n"
              "episode per environment into a replay table, then one update per episode on\n"
              "off_policy.batch_episodes sampled episodes. Prints progress every few seconds,\n"
              "writes OUT/train.csv (one row per iteration or round) and checkpoints to\n"
              "OUT/checkpoints every services.checkpoint_every iterations. --resume DIR continues\n"
              "from DIR's newest checkpoint; for MAPPO with the same results as an uninterrupted\n"
              "run (same seed, same --threads; the online D's window is in the checkpoint too), for\n"
              "QMIX with an empty replay table. D for the pse variant follows this run's own\n"
              "rollouts through the quantifier's window (symmetry.train_samples_per_iteration; 0 or\n"
              "an off-policy learner: estimated once from --d-samples random-policy states) unless\n"
              "--d is given.");
  flags.String("config", "", "experiment config (required)")
      .String("variant", "", "baseline | se | pse (the paper's: C4, one λ) | pse-d4 (D4, λ per element, all elements in C1 per update) | pse-in-place (D4, λ per element, each sample replaced by a copy in place) | config (the config's own, as without --variant); the others override the config's variant and symmetry.group, per_element_lambda, element_draw, copies, augment, copy_anchor, in_place_lr_scale and join_at_most. Wildlife: mpn | eq-mpn | mpn-pse also set mappo.network")
      .Double("level", -1, "symmetry-breaking level (overrides the config)")
      .Int("steps", 0, "environment-step budget (overrides total_env_steps)")
      .Int("seed", -1, "seed (overrides the config)")
      .Int("warm-start", -1, "MAPPO: iterations imitating the task's demonstrator before PPO (overrides mappo.warm_start.iterations; 0: none)")
      .String("out", "runs/train", "output folder")
      .String("resume", "", "DIR: continue the run in DIR from its newest checkpoint (DIR is then the output folder)")
      .Double("d", -1, "use this symmetry degree instead of estimating it")
      .Int("d-samples", 100, "random-policy states for a D estimated once (symmetry.train_samples_per_iteration 0, off-policy learners)")
      .Int("threads", 1, "LibTorch threads (1 ran fastest on 2 cores: the update's matrices are small)")
      .Bool("quiet", "no progress lines");
  if (!flags.Parse(args)) return 0;
  if (flags.GetString("config").empty()) throw Error("--config is required (see --help)");
  train::TrainOptions options;
  options.config = config::LoadConfig(flags.GetString("config"));
  proto::ExperimentConfig& c = options.config;
  if (!flags.GetString("variant").empty()) ApplyVariant(flags.GetString("variant"), &c);
  if (flags.WasSet("level")) {
    if (flags.GetDouble("level") < 0) throw Error("--level must be ≥ 0");
    c.set_level(flags.GetDouble("level"));
  }
  if (flags.WasSet("steps")) {
    if (flags.GetInt("steps") <= 0) throw Error("--steps must be positive");
    c.set_total_env_steps(static_cast<uint64_t>(flags.GetInt("steps")));
  }
  if (flags.WasSet("seed")) c.set_seed(static_cast<uint64_t>(flags.GetInt("seed")));
  if (flags.WasSet("warm-start")) {
    if (flags.GetInt("warm-start") < 0) throw Error("--warm-start must be ≥ 0");
    if (flags.GetInt("warm-start") > 0 && c.algorithm() != proto::MAPPO) throw Error("--warm-start is MAPPO's");
    c.mutable_mappo()->mutable_warm_start()->set_iterations(static_cast<uint32_t>(flags.GetInt("warm-start")));
  }
  options.out_dir = flags.GetString("out");
  if (!flags.GetString("resume").empty()) {
    options.resume = true;
    options.out_dir = flags.GetString("resume");
  }
  options.threads = static_cast<int>(flags.GetInt("threads"));
  options.quiet = flags.GetBool("quiet");
  std::optional<double> fixed_d;
  if (flags.WasSet("d")) {
    if (flags.GetDouble("d") < 0 || flags.GetDouble("d") > 1) throw Error("--d must be in [0, 1]");
    fixed_d = flags.GetDouble("d");
  }
  const std::unique_ptr<train::SymmetrySource> d = train::SymmetryFor(c, fixed_d, static_cast<int>(flags.GetInt("d-samples")));
  const train::TrainSummary s = train::Train(options, *d);
  char mean[64] = "no episodes of its own";  // A budget the warm start used up.
  if (s.mean_return) std::snprintf(mean, sizeof(mean), "mean return (last 100 episodes) %.2f", *s.mean_return);
  std::printf("[train] done: %llu env steps, %llu iterations, %llu episodes in %.1f s; %s; %s\n",
              static_cast<unsigned long long>(s.env_steps), static_cast<unsigned long long>(s.iterations),
              static_cast<unsigned long long>(s.episodes), s.seconds, mean, s.csv_path.c_str());
  return 0;
}

}  // namespace pse::tools
