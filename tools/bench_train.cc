// pse bench train: where the time of a synchronous training run goes.
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include <unistd.h>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "train/train_log.h"
#include "train/trainer.h"
#include "tools/commands.h"
#include "tools/variants.h"

namespace pse::tools {

int BenchTrain(const Args& args) {
  Flags flags("pse bench train",
              "Runs `pse train` (--variant, baseline unless given; no checkpoints kept) on a config for a fixed\n"
              "step budget and reports env steps/s and the share of wall time spent stepping\n"
              "environments, in the Eigen policy (inference) and in MAPPO updates, with the\n"
              "update's agent-samples/s. The default budget takes about a minute on 2 cores.\n"
              "The last line is JSON.");
  flags.String("config", "configs/navigation.pbtxt", "experiment config")
      .String("variant", "baseline", "as pse train's: baseline, se, pse, pse-d4, pse-in-place; wildlife: mpn, eq-mpn, mpn-pse (D held at 1)")
      .Int("steps", 400000, "environment-step budget")
      .Int("threads", 1, "LibTorch threads for updates")
      .Int("seed", 1, "seed")
      .Bool("json", "end with one JSON line (always printed)");
  if (!flags.Parse(args)) return 0;
  if (flags.GetInt("steps") <= 0) throw Error("--steps must be positive");
  train::TrainOptions options;
  options.config = config::LoadConfig(flags.GetString("config"));
  ApplyVariant(flags.GetString("variant"), &options.config);
  options.config.set_total_env_steps(static_cast<uint64_t>(flags.GetInt("steps")));
  options.config.set_seed(static_cast<uint64_t>(flags.GetInt("seed")));
  options.config.mutable_services()->set_checkpoint_every(1u << 30);  // Only the final one.
  options.threads = static_cast<int>(flags.GetInt("threads"));
  options.progress_period_s = 10;
  const std::filesystem::path out = std::filesystem::temp_directory_path() / ("pse-bench-train-" + std::to_string(::getpid()));
  options.out_dir = out.string();
  auto d = train::FixedSymmetry(1.0);
  const train::TrainSummary s = train::Train(options, *d);
  std::filesystem::remove_all(out);

  const double wall = s.seconds;
  const double other = wall - s.env_seconds - s.inference_seconds - s.update_seconds;
  std::printf("train: %.0f env steps/s over %llu steps in %.1f s; env %.0f%%, inference %.0f%%, update %.0f%%, other %.0f%%; "
              "update %.0f agent-samples/s; return %s\n",
              s.env_steps / wall, static_cast<unsigned long long>(s.env_steps), wall, 100 * s.env_seconds / wall,
              100 * s.inference_seconds / wall, 100 * s.update_seconds / wall, 100 * other / wall,
              s.update_samples / s.update_seconds, train::ReturnText(s.mean_return).c_str());
  std::ostringstream json;
  json.precision(5);
  json << "{\"bench\": \"train\", \"task\": \"" << proto::Task_Name(options.config.task()) << "\", \"variant\": \""
       << flags.GetString("variant") << "\", \"env_steps\": "
       << s.env_steps << ", \"wall_s\": " << wall << ", \"env_steps_per_s\": " << s.env_steps / wall
       << ", \"env_share\": " << s.env_seconds / wall << ", \"inference_share\": " << s.inference_seconds / wall
       << ", \"update_share\": " << s.update_seconds / wall << ", \"other_share\": " << other / wall
       << ", \"update_samples_per_s\": " << s.update_samples / s.update_seconds << ", \"mean_return\": ";
  if (s.mean_return) {
    json << *s.mean_return;  // At the stream's precision, as every other number here.
  } else {
    json << "null";
  }
  json << ", \"threads\": " << options.threads << "}";
  std::printf("%s\n", json.str().c_str());
  return 0;
}

}  // namespace pse::tools
