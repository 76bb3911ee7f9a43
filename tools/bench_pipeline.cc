// pse bench pipeline: what a user waits for. For each config and seed it runs
// single-process pse train for --seconds and the service (pse up) with 1 and
// 2 actors for a little longer, one after the other in this run, and reports
// against pse train: env steps trained per second, the share of the actors'
// steps dropped as stale, and the seconds to reach the returns pse train had
// at a quarter of its run and at its end (trailing means, so one noisy row
// does not decide). The JSON `ratio` is the 2-actor service's time to pse
// train's final return over pse train's, on the first config, averaged over
// the seeds (target ≤ 1.0: the service is the fastest way to train).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/process.h"
#include "tools/commands.h"
#include "tools/seed_stats.h"
#include "tools/status_csv.h"

namespace pse::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// (seconds since the process started, mean return) rows of one run, and
// (env steps trained on, mean return) rows.
struct Curve {
  std::vector<std::pair<double, double>> points;
  std::vector<std::pair<double, double>> by_steps;
  double trained_steps = 0, seconds = 0;  // At the end.
  double stale_share = 0;                 // Service only.
};

// Mean return of the rows in (t − window, t]; −∞ with fewer than 3 rows
// there (the first rounds' few episodes say little).
double TrailingMean(const Curve& c, double t, double window) {
  double sum = 0;
  int n = 0;
  for (const auto& [s, r] : c.points) {
    if (s <= t && s > t - window) {
      sum += r;
      ++n;
    }
  }
  return n >= 3 ? sum / n : -std::numeric_limits<double>::infinity();
}

// Mean return of the rows trained on (0.9·steps, steps]; NaN with fewer than 3.
double ReturnAtSteps(const Curve& c, double steps) {
  double sum = 0;
  int n = 0;
  for (const auto& [s, r] : c.by_steps) {
    if (s <= steps && s > 0.9 * steps) {
      sum += r;
      ++n;
    }
  }
  return n >= 3 ? sum / n : std::nan("");
}

// The first row time at which the trailing mean reaches `target`.
std::optional<double> SecondsToReach(const Curve& c, double target, double window) {
  for (const auto& [s, r] : c.points) {
    if (TrailingMean(c, s, window) >= target) return s;
  }
  return std::nullopt;
}

Curve RunTrain(const std::string& self, const std::string& config, uint64_t seed, double seconds, const std::string& dir) {
  SpawnOptions spawn;
  spawn.stdout_file = dir + "-train.log";
  const auto start = Clock::now();
  ChildProcess train({self, "train", "--config", config, "--seed", std::to_string(seed), "--steps", "1000000000", "--out",
                      dir + "/train", "--quiet", "--threads", "1"},
                     spawn);
  // Its CSV's wall column starts after set-up; the offset to our clock is
  // measured when the first row shows up.
  double offset = -1;
  while (std::chrono::duration<double>(Clock::now() - start).count() < seconds) {
    if (train.Wait(std::chrono::milliseconds(100))) throw Error("pse train ended early; see " + spawn.stdout_file);
    if (offset < 0) {
      try {  // A row being written may be cut short: then look again.
        const auto rows = ReadStatusCsv(dir + "/train/train.csv");
        if (!rows.empty()) offset = std::chrono::duration<double>(Clock::now() - start).count() - rows.front().at("wall_s");
      } catch (const std::exception&) {
      }
    }
  }
  train.Stop(std::chrono::milliseconds(5000));
  Curve c;
  for (const StatusRow& r : ReadStatusCsv(dir + "/train/train.csv")) {
    const double s = r.at("wall_s") + std::max(0.0, offset);
    if (r.count("mean_return") > 0) {  // None before an episode has ended.
      c.points.push_back({s, r.at("mean_return")});
      c.by_steps.push_back({r.at("env_steps"), r.at("mean_return")});
    }
    c.trained_steps = r.at("env_steps");
    c.seconds = s;
  }
  if (c.points.size() < 4) throw Error("pse train wrote too few rows; see " + spawn.stdout_file);
  return c;
}

Curve RunService(const std::string& self, const std::string& config, uint64_t seed, int actors, int learners,
                 double seconds, const std::string& dir, const std::vector<std::string>& up_flags) {
  const std::string out = dir + "/up" + std::to_string(actors);
  SpawnOptions spawn;
  spawn.stdout_file = out + ".log";
  std::vector<std::string> argv = {self, "up", "--config", config, "--actors", std::to_string(actors), "--duration",
                                   std::to_string(seconds), "--steps", "0", "--out", out, "--seed", std::to_string(seed), "--run",
                                   "bench-" + std::to_string(::getpid()) + "-" + std::to_string(actors),
                                   "--learners", std::to_string(learners)};
  argv.insert(argv.end(), up_flags.begin(), up_flags.end());
  ChildProcess up(argv, spawn);
  const auto code = up.Wait(std::chrono::milliseconds(static_cast<int>(1000 * (seconds + 60))));
  if (!code || *code != 0) throw Error("pse up failed; see " + spawn.stdout_file);
  Curve c;
  for (const StatusRow& r : ReadStatusCsv(out + "/status.csv")) {
    if (r.at("learner_version") > 0 && r.count("mean_return") > 0) {
      c.points.push_back({r.at("seconds"), r.at("mean_return")});
      c.by_steps.push_back({r.at("trained_steps"), r.at("mean_return")});
    }
    c.trained_steps = r.at("trained_steps");
    c.seconds = r.at("seconds");
    c.stale_share = r.at("stale_share");
  }
  if (c.points.size() < 4) throw Error("pse up produced too few status rows; see " + spawn.stdout_file);
  return c;
}

std::string Seconds(const std::optional<double>& s) {
  if (!s) return "not reached";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f s", *s);
  return buf;
}

}  // namespace

int BenchPipeline(const Args& args) {
  Flags flags("pse bench pipeline",
              "Time to a return through the whole service against single-process pse train, measured\n"
              "in this run, one after the other: pse train for --seconds and pse up with 1 and 2 actors\n"
              "for 1.25 × --seconds, per config and seed; every second seed runs the service first (a\n"
              "machine whose speed drifts would otherwise always give the second command the slower\n"
              "machine). Reports trained env steps/s, the stale-dropped share of the actors' steps, and\n"
              "the seconds to reach the return pse train had at a quarter of its run and at its end.\n"
              "The last line is JSON; ratio = the 2-actor service's time to pse train's final return /\n"
              "pse train's, first config, mean over seeds (target <= 1).");
  flags.Bool("json", "end with one JSON line (always printed)")
      .String("configs", "configs/navigation.pbtxt,configs/formation_change.pbtxt", "experiment configs, comma-separated")
      .String("seeds", "1", "seeds, comma-separated")
      .Double("seconds", 120, "seconds of pse train per config and seed")
      .String("actors", "1,2", "actor counts of the service runs, comma-separated")
      .Int("learners", 0, "learner processes of the service runs (0: each config's services.learners)")
      .String("order", "alternate", "alternate (every second seed runs the service first) or train-first")
      .String("up-flags", "", "more pse up flags for the service runs, space-separated (e.g. --background-idle)")
      .String("keep", "", "keep every run's files (train.csv, status.csv, logs) in this folder");
  if (!flags.Parse(args)) return 0;
  const double seconds = flags.GetDouble("seconds");
  std::vector<std::string> up_flags;
  {
    std::istringstream words(flags.GetString("up-flags"));
    for (std::string w; words >> w;) up_flags.push_back(w);
  }
  if (seconds < 20) throw Error("--seconds must be at least 20");
  const std::vector<std::string> actor_counts = ListFlagItems(flags.GetString("actors"));
  if (std::set<std::string>(actor_counts.begin(), actor_counts.end()).size() != actor_counts.size()) {
    throw Error("--actors lists a count twice: " + flags.GetString("actors"));
  }
  const std::string order = flags.GetString("order");
  if (order != "alternate" && order != "train-first") throw Error("--order must be alternate or train-first, not '" + order + "'");
  // At least 6 s: the service writes a status row every 2 s, its default
  // (the run a user starts; rows every second fell into a slower mode more
  // often, results/service), and a trailing mean needs 3 rows.
  const double window = std::max(6.0, 0.05 * seconds);
  const std::string self = SelfExecutable();
  const std::string tmp = (fs::temp_directory_path() / ("pse-bench-pipeline-" + std::to_string(::getpid()))).string();
  fs::remove_all(tmp);
  fs::create_directories(tmp);

  std::string json = "{\"bench\": \"pipeline\", \"seconds\": " + std::to_string(seconds) + ", \"configs\": [";
  double headline_sum = 0;
  int headline_n = 0;
  bool headline_reached = true;
  const std::vector<std::string> configs = ListFlagItems(flags.GetString("configs"));
  std::string summary_json;
  int runs = 0;  // Entries in json's list so far.
  for (size_t ci = 0; ci < configs.size(); ++ci) {
    const std::string& config_path = configs[ci];
    // Per actor count, over seeds: time ratios to the two returns, and the return differences
    // (service − pse train) at pse train's final wall time and at its final trained steps.
    std::map<int, std::vector<double>> ratio_early, ratio_late, d_wall, d_steps;
    const proto::ExperimentConfig config = config::LoadConfig(config_path);  // A clear error before anything runs.
    const int learners = flags.GetInt("learners") > 0 ? static_cast<int>(flags.GetInt("learners"))
                                                       : static_cast<int>(config.services().learners());
    const std::vector<std::string> seeds = ListFlagItems(flags.GetString("seeds"));
    for (size_t si = 0; si < seeds.size(); ++si) {
      const std::string& seed_text = seeds[si];
      const uint64_t seed = std::stoull(seed_text);
      const std::string dir = tmp + "/" + std::to_string(ci) + "-" + seed_text;
      fs::create_directories(dir);
      std::map<int, Curve> services;
      auto run_services = [&] {
        for (const std::string& actors_text : actor_counts) {
          const int actors = std::stoi(actors_text);
          std::printf("%s, seed %s: pse up, %d actor%s, for %.0f s …\n", config_path.c_str(), seed_text.c_str(), actors,
                      actors > 1 ? "s" : "", 1.25 * seconds);
          std::fflush(stdout);
          services[actors] = RunService(self, config_path, seed, actors, learners, 1.25 * seconds, dir, up_flags);
        }
      };
      const bool service_first = order == "alternate" && si % 2 == 1;
      if (service_first) run_services();
      std::printf("%s, seed %s: pse train for %.0f s …\n", config_path.c_str(), seed_text.c_str(), seconds);
      std::fflush(stdout);
      const Curve train = RunTrain(self, config_path, seed, seconds, dir);
      if (!service_first) run_services();
      const double early = TrailingMean(train, 0.25 * seconds, window), late = TrailingMean(train, train.seconds, window);
      const std::optional<double> train_early = SecondsToReach(train, early, window), train_late = SecondsToReach(train, late, window);
      std::printf("  pse train: %.0f trained steps/s; return %.2f at %s, %.2f at %s\n", train.trained_steps / train.seconds,
                  early, Seconds(train_early).c_str(), late, Seconds(train_late).c_str());
      std::fflush(stdout);
      json += std::string(runs++ > 0 ? ", " : "") + "{\"config\": \"" +
              config_path + "\", \"seed\": " + seed_text + ", \"service_first\": " + (service_first ? "true" : "false") +
              ", \"train_steps_per_s\": " +
              std::to_string(train.trained_steps / train.seconds) + ", \"targets\": [" + std::to_string(early) + ", " +
              std::to_string(late) + "], \"train_seconds\": [" + std::to_string(train_early.value_or(-1)) + ", " +
              std::to_string(train_late.value_or(-1)) + "]";
      for (const std::string& actors_text : actor_counts) {
        const int actors = std::stoi(actors_text);
        const Curve& svc = services.at(actors);
        const std::optional<double> to_early = SecondsToReach(svc, early, window), to_late = SecondsToReach(svc, late, window);
        // Not reached: the ratio is at least the run's length over pse train's time.
        const double late_ratio = to_late ? *to_late / *train_late : svc.seconds / *train_late;
        const double early_ratio = to_early ? *to_early / *train_early : svc.seconds / *train_early;
        std::printf("  pse up, %d actor%s: %.0f trained steps/s (%.2f× train), %.1f %% of the steps dropped stale; "
                    "%.2f at %s (%s%.2f×), %.2f at %s (%s%.2f×)\n",
                    actors, actors > 1 ? "s" : "", svc.trained_steps / svc.seconds,
                    (svc.trained_steps / svc.seconds) / (train.trained_steps / train.seconds), 100 * svc.stale_share, early,
                    Seconds(to_early).c_str(), to_early ? "" : "> ", early_ratio, late, Seconds(to_late).c_str(),
                    to_late ? "" : "> ", late_ratio);
        std::fflush(stdout);
        json += ", \"service_" + std::to_string(actors) + "\": {\"trained_steps_per_s\": " +
                std::to_string(svc.trained_steps / svc.seconds) + ", \"stale_share\": " + std::to_string(svc.stale_share) +
                ", \"seconds\": [" + std::to_string(to_early.value_or(-1)) + ", " + std::to_string(to_late.value_or(-1)) +
                "], \"time_ratio\": " + std::to_string(late_ratio) + "}";
        ratio_early[actors].push_back(early_ratio);
        ratio_late[actors].push_back(late_ratio);
        d_wall[actors].push_back(TrailingMean(svc, train.seconds, window) - late);
        d_steps[actors].push_back(ReturnAtSteps(svc, train.trained_steps) - ReturnAtSteps(train, train.trained_steps));
        if (ci == 0 && actors == 2) {
          headline_sum += late_ratio;
          ++headline_n;
          headline_reached = headline_reached && to_late.has_value();
        }
      }
      json += "}";
    }
    for (const auto& [actors, ratios] : ratio_late) {
      const SeedStats e = SummariseSeeds(ratio_early[actors]), l = SummariseSeeds(ratios),
                      w = SummariseSeeds(d_wall[actors]), st = SummariseSeeds(d_steps[actors]);
      std::printf("%s, %d actor%s, over seeds:\n  time to the early return / pse train's: %s\n"
                  "  time to the final return / pse train's: %s\n"
                  "  return minus pse train's at its final wall time: %s\n"
                  "  return minus pse train's at its final trained steps: %s\n",
                  config_path.c_str(), actors, actors > 1 ? "s" : "", SeedStatsText(e).c_str(), SeedStatsText(l).c_str(),
                  SeedStatsText(w).c_str(), SeedStatsText(st).c_str());
      summary_json += std::string(summary_json.empty() ? "" : ", ") + "{\"config\": \"" + config_path +
                      "\", \"actors\": " + std::to_string(actors) + ", \"time_ratio_early\": " + SeedStatsJson(e) +
                      ", \"time_ratio_final\": " + SeedStatsJson(l) + ", \"return_diff_at_equal_wall\": " + SeedStatsJson(w) +
                      ", \"return_diff_at_equal_steps\": " + SeedStatsJson(st) + "}";
    }
  }
  if (!flags.GetString("keep").empty()) {
    fs::create_directories(flags.GetString("keep"));
    fs::copy(tmp, flags.GetString("keep"), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
  fs::remove_all(tmp);
  const double ratio = headline_n ? headline_sum / headline_n : 0;
  std::printf("pipeline: ratio %s%.3f (2 actors' time to pse train's final return / pse train's; target <= 1.0)\n",
              headline_reached ? "" : ">= ", ratio);
  std::printf("%s], \"summary\": [%s], \"ratio\": %.4f, \"ratio_is_lower_bound\": %s}\n", json.c_str(),
              summary_json.c_str(), ratio, headline_reached ? "false" : "true");
  return 0;
}

}  // namespace pse::tools
