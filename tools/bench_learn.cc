// pse bench inference / pse bench learner: the LibTorch-side benchmarks.
#include <cstdio>

#include "bench/inference_bench.h"
#include "bench/learner_bench.h"
#include "bench/learners_bench.h"
#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "tools/commands.h"
#include "tools/variants.h"

namespace pse::tools {

int BenchInference(const Args& args) {
  Flags flags("pse bench inference",
              "Times the formation-change actor (8 → 64 → 64 → 2, LayerNorms) through the Eigen\n"
              "path that actors use and through LibTorch (OpenBLAS, inference mode, one thread)\n"
              "on the same weights and inputs, at batch 1, 8 and 32. The last line is JSON with\n"
              "eigen_us and torch_us per call, ratio_b1 = torch/eigen at batch 1 (target >= 3)\n"
              "and ratio_b32 (target >= 1).");
  flags.Bool("json", "end with one JSON line (always printed)").Int("calls", 20000, "calls per measurement");
  if (!flags.Parse(args)) return 0;
  if (flags.GetInt("calls") < 10) throw Error("--calls must be ≥ 10");
  const bench::InferenceResult r = bench::RunInferenceBench(static_cast<int>(flags.GetInt("calls")));
  std::printf("inference: outputs agree to %.2g\n%s\n", r.max_abs_diff, r.Json().c_str());
  return 0;
}

int BenchLearner(const Args& args) {
  Flags flags("pse bench learner",
              "Times MAPPO updates on one batch of --config's shape (navigation: 128 envs × 25 steps\n"
              "× 3 agents, 10 epochs): a baseline update, the config's own PSE update and pse-d4's\n"
              "(every element of D4 joins each update), λ = 1, interleaved in the same run; per update\n"
              "and per env step; and the config's PSE with one element alone in C1 (navigation's levels\n"
              "4 and 8, where symmetry.join_at_most joins its copy). With --algorithm qmix|maddpg, updates on 32 sampled navigation\n"
              "episodes, baseline against pse. The last line is JSON with samples_per_s,\n"
              "pse_overhead = the config's pse time / baseline time (target <= 2.0), pse_d4_overhead,\n"
              "pse_one_element_overhead,\n"
              "the per-update and per-env-step times and copies, critic_thread_speedup: the pse\n"
              "update with the critic's passes on the actor's thread over the default, its own thread,\n"
              "and flat_adam_speedup: an Adam step of the actor's and critic's tensors, LibTorch's over\n"
              "the learners' FlatAdam (the same steps).");
  flags.Bool("json", "end with one JSON line (always printed)")
      .String("algorithm", "mappo", "mappo | qmix | maddpg")
      .String("config", "configs/navigation.pbtxt", "MAPPO: the config whose shape and PSE settings are timed")
      .Int("rounds", 3, "interleaved rounds; the best of each counts")
      .Int("threads", 1, "LibTorch threads");
  if (!flags.Parse(args)) return 0;
  if (flags.GetInt("rounds") < 1) throw Error("--rounds must be ≥ 1");
  const std::string algorithm = flags.GetString("algorithm");
  const int rounds = static_cast<int>(flags.GetInt("rounds")), threads = static_cast<int>(flags.GetInt("threads"));
  bench::LearnerBenchResult r;
  if (algorithm == "mappo") {
    bench::MappoBenchConfigs configs;
    const proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
    if (config.algorithm() != proto::MAPPO) throw Error("--config: " + flags.GetString("config") + " does not run MAPPO");
    configs.baseline = configs.pse = configs.pse_d4 = config;
    ApplyVariant("baseline", &configs.baseline);
    if (config.variant() == proto::BASELINE) ApplyVariant("pse", &configs.pse);  // A baseline config: the paper's pse.
    ApplyVariant("pse-d4", &configs.pse_d4);
    r = bench::RunLearnerBench(configs, rounds, threads);
  } else if (algorithm == "qmix" || algorithm == "maddpg") {
    r = bench::RunOffPolicyLearnerBench(algorithm == "qmix" ? proto::QMIX : proto::MADDPG, rounds, threads);
  } else {
    throw Error("--algorithm: choose mappo, qmix or maddpg (got '" + algorithm + "')");
  }
  std::printf("learner: %.0f samples/s baseline, pse overhead %.2f (target <= 2.0)", r.baseline_samples_per_s, r.pse_overhead);
  if (r.env_steps > 0) {
    std::printf(", pse-d4 overhead %.2f; per env step %.1f / %.1f / %.1f us (baseline / pse / pse-d4); "
                "one element alone in C1 %.2f", r.pse_d4_overhead, 1e3 * r.baseline_ms / r.env_steps,
                1e3 * r.pse_ms / r.env_steps, 1e3 * r.pse_d4_ms / r.env_steps, r.pse_one_element_overhead);
  }
  if (r.critic_thread_speedup > 0) std::printf(", critic thread %.2fx", r.critic_thread_speedup);
  if (r.flat_adam_speedup > 0) std::printf(", FlatAdam %.2fx Adam's step", r.flat_adam_speedup);
  std::printf("\n%s\n", r.Json().c_str());
  return 0;
}

int BenchLearners(const Args& args) {
  Flags flags("pse bench learners",
              "Times one MAPPO iteration (navigation, 32 envs × 50 steps × 3 agents, PSE on) by one\n"
              "learner and by two data-parallel ranks over c10d Gloo on loopback (each half the\n"
              "envs, gradients all-reduced before every step), interleaved in the same run. The last\n"
              "line is JSON with updates/s and samples/s for M = 1 and 2, the speedup, and the share\n"
              "of rank 0's time spent in all-reduces.");
  flags.Bool("json", "end with one JSON line (always printed)").Int("rounds", 3, "interleaved rounds; the best of each counts");
  if (!flags.Parse(args)) return 0;
  if (flags.GetInt("rounds") < 1) throw Error("--rounds must be ≥ 1");
  const bench::LearnersBenchResult r = bench::RunLearnersBench(static_cast<int>(flags.GetInt("rounds")));
  std::printf("learners: %.2f updates/s with one, %.2f with two ranks (speedup %.2f), all-reduce %.0f %% of a rank's time\n%s\n",
              r.one_updates_per_s, r.two_updates_per_s, r.speedup, 100 * r.collective_share, r.Json().c_str());
  return 0;
}

}  // namespace pse::tools
