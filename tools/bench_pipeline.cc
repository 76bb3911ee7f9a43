// pse bench pipeline: env steps trained per second through the whole service
// (pse up with 1 and 2 actors) against single-process pse train on the same
// config, measured in the same run.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/process.h"
#include "tools/commands.h"
#include "tools/status_csv.h"

namespace pse::tools {

namespace fs = std::filesystem;

int BenchPipeline(const Args& args) {
  Flags flags("pse bench pipeline",
              "Runs the service (pse up) with 1 and then 2 actors, and single-process pse train, on\n"
              "the same config, one after the other in this run. Throughput is environment steps\n"
              "the learner trained on per second (learner versions × steps per update, after a\n"
              "warm-up). The last line is JSON with service_1_actor, service_2_actors, train and\n"
              "ratio = service with 1 actor / train (target >= 0.8: the transport costs <= 20 %).");
  flags.Bool("json", "end with one JSON line (always printed)")
      .String("config", "configs/navigation.pbtxt", "experiment config")
      .Double("seconds", 40, "seconds per measurement")
      .Double("warmup", 10, "seconds ignored at the start of each service run");
  if (!flags.Parse(args)) return 0;
  const std::string config_path = flags.GetString("config");
  const proto::ExperimentConfig config = config::LoadConfig(config_path);
  const double per_update = double(config.mappo().rollout_steps()) * config.env().num_envs();
  const double seconds = flags.GetDouble("seconds"), warmup = flags.GetDouble("warmup");
  if (seconds <= warmup + 5) throw Error("--seconds must exceed --warmup by more than 5");
  const std::string self = SelfExecutable();
  const std::string tmp = (fs::temp_directory_path() / ("pse-bench-pipeline-" + std::to_string(::getpid()))).string();
  fs::remove_all(tmp);

  double service[3] = {0, 0, 0};
  for (int actors : {1, 2}) {
    const std::string out = tmp + "/up" + std::to_string(actors);
    SpawnOptions spawn;
    spawn.stdout_file = tmp + "-up" + std::to_string(actors) + ".log";
    fs::create_directories(tmp);
    ChildProcess up({self, "up", "--config", config_path, "--actors", std::to_string(actors), "--duration",
                     std::to_string(seconds), "--out", out, "--run", "bench-" + std::to_string(::getpid()) + "-" +
                     std::to_string(actors), "--status-period", "1"},
                    spawn);
    const auto code = up.Wait(std::chrono::milliseconds(static_cast<int>(1000 * (seconds + 60))));
    if (!code || *code != 0) throw Error("pse up failed; see " + spawn.stdout_file);
    // (seconds, learner version) of the first row after the warm-up and of the last row.
    std::pair<double, double> first{-1, 0}, last{-1, 0};
    for (const StatusRow& r : ReadStatusCsv(out + "/status.csv")) {
      const std::pair<double, double> row{r.at("seconds"), r.at("learner_version")};
      if (row.first >= warmup && first.first < 0) first = row;
      last = row;
    }
    if (first.first < 0 || last.first <= first.first) throw Error("pse up produced too few status rows");
    service[actors] = (last.second - first.second) * per_update / (last.first - first.first);
    std::printf("  service, %d actor%s: %.0f trained env steps/s\n", actors, actors > 1 ? "s" : "", service[actors]);
    std::fflush(stdout);
  }
  // Single process, for about as long: a budget from the service's own rate.
  const uint64_t budget = static_cast<uint64_t>(std::max(per_update * 10, service[1] * (seconds - warmup)));
  const auto start = std::chrono::steady_clock::now();
  SpawnOptions spawn;
  spawn.stdout_file = tmp + "-train.log";
  ChildProcess train({self, "train", "--config", config_path, "--steps", std::to_string(budget), "--out", tmp + "/train",
                      "--quiet", "--d", "1", "--threads", "1"},
                     spawn);
  const auto code = train.Wait(std::chrono::milliseconds(static_cast<int>(1000 * (10 * seconds + 120))));
  if (!code || *code != 0) throw Error("pse train failed; see " + spawn.stdout_file);
  const double train_rate = budget / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  single-process pse train: %.0f env steps/s\n", train_rate);
  fs::remove_all(tmp);
  const double ratio = train_rate > 0 ? service[1] / train_rate : 0;
  std::printf("pipeline: ratio %.3f (target >= 0.8)\n", ratio);
  std::printf("{\"bench\": \"pipeline\", \"service_1_actor\": %.1f, \"service_2_actors\": %.1f, \"train\": %.1f, \"ratio\": %.4f}\n",
              service[1], service[2], train_rate, ratio);
  return 0;
}

}  // namespace pse::tools
