// pse up: the one-command local cluster — replay, quantifier, learner and N
// actors as supervised child processes on the loopback bus, with a live status
// line and a status CSV. pse status: the newest weights and symmetry estimate
// of a run, from any terminal.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/config/config.h"
#include "core/crash_loop.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/flags.h"
#include "core/free_port.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/security/material.h"
#include "core/service.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "train/train_log.h"
#include "sim/task_specs.h"
#include "tools/commands.h"
#include "tools/learner_phases.h"
#include "rollout/gated_weights.h"

namespace pse::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Child {
  Child(std::string n, std::string b, std::vector<std::string> e, bool r)
      : name(std::move(n)), binary(std::move(b)), extra(std::move(e)), restart(r) {}
  std::string name;     // replay, quantifier, learner, actor-0, …
  std::string binary;   // pse-replay, …
  std::vector<std::string> extra;
  bool restart = true;  // Actors, replay, quantifier: yes. Learner: only from a checkpoint.
  std::unique_ptr<ChildProcess> process;
  uint16_t metrics_port = 0;
  std::string log;
  int restarts = 0;
  std::string body;     // Last scrape.
  bool healthy = false;
  CrashLoop crash_loop;                      // Quick failures in a row, and the back-off they earn.
  std::chrono::steady_clock::time_point started, restart_at;
  bool backing_off = false;                  // Exited; started again at restart_at.
  std::string gave_up;                       // Not restarted any more: its last error.
};

// A child's last error from its log: its fatal line ("pse-learner: …", what
// a service prints when it exits on an error) or the last line spdlog marked
// error or critical, without its timestamp (so that two failures compare);
// empty if none.
std::string LastErrorLine(const std::string& log, const std::string& binary) {
  const std::string text = ReadWholeFile(log).value_or("");
  std::string last_error;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    if (line.rfind(binary + ": ", 0) == 0) {
      last_error = line;
    } else if (line.find("[error]") != std::string::npos || line.find("[critical]") != std::string::npos) {
      const size_t stamp_end = line.front() == '[' ? line.find("] ") : std::string::npos;
      last_error = stamp_end == std::string::npos ? line : line.substr(stamp_end + 2);
    }
    begin = end + 1;
  }
  return last_error;
}

double Value(const std::string& body, const std::string& series, double fallback = 0) {
  return PrometheusValue(body, series).value_or(fallback);
}

// --secure: the run's DDS Security material in OUT/security (made once, then
// reused) and a copy of the config that turns it on, for every child.
// The grants name the run's partition: material of another run is made again.
std::string SecureConfig(proto::ExperimentConfig config, const std::string& out, const std::string& run) {
  const std::string dir = fs::absolute(out + "/security").lexically_normal().string();
  const std::string grant = ReadWholeFile(dir + "/actor/permissions.p7s").value_or("");
  if (!fs::exists(dir + "/governance.p7s") || grant.find("<partition>" + run + "</partition>") == std::string::npos) {
    security::MaterialOptions material;
    material.out_dir = dir;
    material.validity = security::ValidForDays(30);
    material.partition = run;
    security::WriteSecurityMaterial(material);
    std::printf("[up] DDS Security material for every role of run '%s' in %s\n", run.c_str(), dir.c_str());
  }
  config.mutable_bus()->mutable_security()->set_directory(dir);
  config.mutable_bus()->mutable_security()->clear_role();
  const std::string path = out + "/config.secure.pbtxt";
  WriteFileAtomically(path, config::EffectiveConfigText(config));
  return path;
}

// The wrappers pse up starts children through (nice, chrt, taskset): a
// missing one would make a child exit at once with no error line of its own,
// which the crash loop cannot tell from a quick success, over and over.
void RequireWrapper(const char* path, const char* flag) {
  if (::access(path, X_OK) != 0) {
    throw Error(std::string(path) + " is not there to run (" + flag + "; Debian: util-linux, coreutils)");
  }
}

}  // namespace

int Up(const Args& args) {
  Flags flags("pse up",
              "Starts a local training cluster: pse-replay, pse-quantifier, pse-learner and N pse-actor\n"
              "processes on the loopback DDS bus, and supervises them: an actor, the replay or the\n"
              "quantifier that dies is reported and restarted; a learner that dies is restarted from\n"
              "its newest checkpoint, or the run stops if it has none. Prints a status line every few\n"
              "seconds (env steps, steps/s, trained steps/s and the share the learner waited for\n"
              "batches, mean return, D, λ1, λ2, learner version, policy lag, health) and writes it to\n"
              "OUT/status.csv; logs go to OUT/logs/. The run ends when the\n"
              "learner has trained on its budget of env steps (--steps, default total_env_steps), at the\n"
              "end of --duration or on Ctrl-C: every child is stopped and pse up exits 0.");
  flags.String("config", "configs/formation_change.pbtxt", "experiment config")
      .Int("actors", -1, "actor processes (default: services.actors)")
      .Int("learners", -1, "data-parallel learner processes, MAPPO (default: services.learners)")
      .Double("duration", 0, "seconds to run at most (0: no limit)")
      .Int("steps", -1, "env steps the learner trains on before the run ends (default: total_env_steps; 0: no budget, "
                        "until --duration or Ctrl-C)")
      .String("out", "", "output folder (default: runs/up-RUN)")
      .String("run", "", "run id (default: the config's run_id)")
      .Int("seed", -1, "seed (overrides the config's; the children read OUT/config.seed.pbtxt)")
      .Double("status-period", 2.0, "seconds between status lines")
      .String("learner-cpus", "", "pin the learner (and replay, quantifier) to these CPUs, e.g. 0 (taskset -c)")
      .String("actor-cpus", "", "pin the actors to these CPUs, e.g. 1: stands in for actors on other machines")
      .Int("background-nice", 5, "nice level of the actors and the quantifier: the learner, the bottleneck, goes first")
      .Bool("background-idle", "run the actors and the quantifier as SCHED_IDLE (chrt --idle) instead of at "
                                "--background-nice: they get a core only when the learner leaves one idle")
      .Bool("secure", "DDS Security for the run: material in OUT/security, every child authenticated and encrypted");
  if (!flags.Parse(args)) return 0;
  std::string config_path = flags.GetString("config");
  proto::ExperimentConfig config = config::LoadConfig(config_path);
  config::CheckServicesCanRun(config);
  const std::string run = flags.GetString("run").empty() ? config.run_id() : flags.GetString("run");
  const int actors = flags.GetInt("actors") >= 0 ? static_cast<int>(flags.GetInt("actors")) : static_cast<int>(config.services().actors());
  const int learners = flags.GetInt("learners") >= 1 ? static_cast<int>(flags.GetInt("learners"))
                                                     : static_cast<int>(config.services().learners());
  if (const std::string why = config::LearnerGroupRefusal(config, learners); !why.empty()) {
    throw Error("pse up: --learners " + std::to_string(learners) + ": " + why);
  }
  const std::string out = flags.GetString("out").empty() ? "runs/up-" + run : flags.GetString("out");
  fs::create_directories(out + "/logs");
  if (flags.WasSet("steps") && flags.GetInt("steps") < 0) throw Error("pse up: --steps must be ≥ 0");
  if (flags.WasSet("seed")) {
    if (flags.GetInt("seed") < 0) throw Error("pse up: --seed must be ≥ 0");
    config.set_seed(static_cast<uint64_t>(flags.GetInt("seed")));
    config_path = out + "/config.seed.pbtxt";
    WriteFileAtomically(config_path, config::EffectiveConfigText(config));
  }
  if (flags.GetBool("secure")) config_path = SecureConfig(config, out, run);
  const std::string bin = fs::path(SelfExecutable()).parent_path().string();
  const std::vector<std::string> common = {"--config", config_path, "--run", run};
  // Actors are paced by credit and have a whole update of slack; the quantifier's D can wait too.
  // Each wrapper execs in place: the child keeps its pid.
  std::vector<std::string> background_wrapper;
  if (flags.GetBool("background-idle")) {
    RequireWrapper("/usr/bin/chrt", "--background-idle");
    background_wrapper = {"/usr/bin/chrt", "--idle", "0"};
  } else if (flags.GetInt("background-nice") != 0) {
    RequireWrapper("/usr/bin/nice", "--background-nice");
    background_wrapper = {"/usr/bin/nice", "-n", std::to_string(flags.GetInt("background-nice"))};
  }
  if (!flags.GetString("learner-cpus").empty() || !flags.GetString("actor-cpus").empty()) {
    RequireWrapper("/usr/bin/taskset", "--learner-cpus / --actor-cpus");
  }

  std::vector<Child> children;
  // The off-policy replay's table is saved beside the learner's checkpoints (as the services' defaults).
  children.emplace_back("replay", "pse-replay", std::vector<std::string>{"--checkpoint-dir", out + "/checkpoints/replay"},
                        true);
  children.emplace_back("quantifier", "pse-quantifier", std::vector<std::string>{}, true);
  // Learner ranks follow the quantifier (children[2] is rank 0); one port for
  // their rendezvous for the whole run, so restarted ranks find each other.
  const uint16_t rendezvous = learners > 1 ? FreeLoopbackPort() : 0;
  for (int r = 0; r < learners; ++r) {
    std::vector<std::string> extra = {"--checkpoint-dir", out + "/checkpoints"};
    if (flags.WasSet("steps")) extra.insert(extra.end(), {"--steps", std::to_string(flags.GetInt("steps"))});
    if (learners > 1) {
      extra.insert(extra.end(), {"--rank", std::to_string(r), "--learners", std::to_string(learners), "--rendezvous-port",
                                 std::to_string(rendezvous)});
      // Rank 0 keeps the configured metrics port; the others take free ones (they share this host).
      if (r > 0) extra.insert(extra.end(), {"--metrics-port", "0"});
    }
    children.emplace_back(learners > 1 ? "learner-" + std::to_string(r) : "learner", "pse-learner", extra, false);
  }
  auto is_learner = [](const Child& c) { return c.binary == "pse-learner"; };
  for (int i = 0; i < actors; ++i) {
    children.emplace_back("actor-" + std::to_string(i), "pse-actor",
                          std::vector<std::string>{"--index", std::to_string(i), "--id", "actor-" + std::to_string(i)}, true);
  }
  auto start = [&](Child& c) {
    const std::string& cpus = c.binary == "pse-actor" ? flags.GetString("actor-cpus") : flags.GetString("learner-cpus");
    const bool background = c.binary == "pse-actor" || c.binary == "pse-quantifier";
    std::vector<std::string> argv = background ? background_wrapper : std::vector<std::string>{};
    if (!cpus.empty()) argv.insert(argv.end(), {"/usr/bin/taskset", "-c", cpus});
    argv.push_back(bin + "/" + c.binary);
    argv.insert(argv.end(), common.begin(), common.end());
    argv.insert(argv.end(), c.extra.begin(), c.extra.end());
    c.log = out + "/logs/" + c.name + (c.restarts ? "." + std::to_string(c.restarts) : "") + ".log";
    SpawnOptions spawn;
    spawn.stdout_file = c.log;
    c.process = std::make_unique<ChildProcess>(argv, spawn);
    c.metrics_port = 0;
    c.started = Clock::now();
    c.backing_off = false;
    std::printf("[up] started %s (pid %d), log %s\n", c.name.c_str(), c.process->pid(), c.log.c_str());
  };
  InstallStopHandlers();
  const uint64_t budget_steps = flags.WasSet("steps") ? static_cast<uint64_t>(flags.GetInt("steps")) : config.total_env_steps();
  std::string until = budget_steps > 0 ? "until the learner has trained on " + std::to_string(budget_steps) + " env steps" : "";
  if (flags.GetDouble("duration") > 0) {
    until += (until.empty() ? "for " : " or for ") + std::to_string(static_cast<int>(flags.GetDouble("duration"))) + " s";
  }
  until += until.empty() ? "Ctrl-C to stop" : " (Ctrl-C stops it sooner)";
  const bool secure = flags.GetBool("secure") || config.bus().has_security();
  std::printf("[up] run '%s' on DDS domain %u%s: replay, quantifier, %d learner%s, %d actors; %s\n", run.c_str(),
              config.bus().dds_domain(), secure ? " with DDS Security" : "", learners, learners > 1 ? "s" : "", actors,
              until.c_str());
  for (auto& c : children) start(c);
  std::fflush(stdout);

  const int agents = sim::MakeTaskSpec(config.task(), sim::EnvOptionsFromConfig(config)).num_agents;
  std::ofstream csv(out + "/status.csv");
  csv << "seconds,env_steps,steps_per_s,mean_return,D,lambda_augment,lambda_loss,learner_version,min_actor_version,"
         "max_policy_lag,replay_ok,quantifier_ok,learner_ok,actors_ok,replay_chunks,trained_steps,trained_per_s,"
         "stale_share,dropped_share,actor_wait_s,eval_version,eval_success,eval_risky,learner_env_steps,"
         "mean_return_per_agent,learner_wait_share,learner_update_share\n";
  const auto begin = Clock::now();
  auto next_status = begin + milliseconds(static_cast<int>(1000 * flags.GetDouble("status-period")));
  auto next_done_check = begin;
  double last_steps = 0, last_time = 0, last_trained = 0;
  std::optional<LearnerPhases> last_phases;  // Rank 0's newest reading.
  train::FleetReturnWindow fleet_return;
  int exit_code = 0;
  bool stop = false;
  while (!stop) {
    std::this_thread::sleep_for(milliseconds(100));
    const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
    if (StopRequested() || (flags.GetDouble("duration") > 0 && elapsed >= flags.GetDouble("duration"))) break;
    for (auto& c : children) {
      if (!c.gave_up.empty()) continue;
      if (c.backing_off) {
        if (Clock::now() < c.restart_at) continue;
        ++c.restarts;
        start(c);
        continue;
      }
      const auto code = c.process->Wait(milliseconds(0));
      if (!code) continue;
      std::printf("[up] %s (pid %d) exited with status %d\n", c.name.c_str(), c.process->pid(), *code);
      // One that reads, not merely a file: an empty one is what a power loss after its rename leaves.
      if (!c.restart && learner::FindReadableCheckpoint(out + "/checkpoints").empty()) {
        std::printf("[up] stopping the run: the learner died before writing a checkpoint (see %s)\n", c.log.c_str());
        exit_code = 1;
        stop = true;
        break;
      }
      // A child that cannot start is not restarted every second forever.
      // A child killed by a signal (status 128 + n) did not fail: chaos, the OOM killer, a user.
      const std::string error = *code >= 128 ? "" : LastErrorLine(c.log, c.binary);
      const std::optional<double> delay =
          c.crash_loop.OnExit(std::chrono::duration<double>(Clock::now() - c.started).count(), error);
      if (!delay) {
        c.gave_up = error;
        std::printf("[up] %s failed %d times in a row the same way, each soon after its start: not restarting it; its error: %s\n",
                    c.name.c_str(), c.crash_loop.failures_in_a_row(), c.gave_up.c_str());
        if (c.binary != "pse-actor") {
          std::printf("[up] stopping the run: it cannot go on without the %s (see %s)\n", c.name.c_str(), c.log.c_str());
          exit_code = 1;
          stop = true;
          break;
        }
        continue;
      }
      if (is_learner(c) && learners > 1) {
        // The group lost a rank: the others cannot go on; all re-form from rank 0's newest checkpoint
        // (after the exiting rank's back-off: a failure that repeats is not restarted every second).
        std::printf("[up] learner group lost %s: restarting all %d ranks from the newest checkpoint", c.name.c_str(),
                    learners);
        if (*delay > 0) {
          std::printf(" in %.1f s (%d quick failures in a row, each: %s)", *delay, c.crash_loop.failures_in_a_row(),
                      error.c_str());
        }
        std::printf("\n");
        for (auto& other : children) {
          if (is_learner(other) && &other != &c) other.process->Signal(SIGTERM);
        }
        for (auto& other : children) {
          if (!is_learner(other)) continue;
          if (&other != &c) other.process->Stop(milliseconds(8000));
          if (*delay > 0) {
            other.backing_off = true;
            other.restart_at = Clock::now() + milliseconds(static_cast<int>(1000 * *delay));
          } else {
            ++other.restarts;
            start(other);
          }
        }
        break;
      }
      if (*delay > 0) {
        std::printf("[up] restarting %s in %.1f s (%d quick failures in a row, each: %s)\n", c.name.c_str(), *delay,
                    c.crash_loop.failures_in_a_row(), error.c_str());
        c.backing_off = true;
        c.restart_at = Clock::now() + milliseconds(static_cast<int>(1000 * *delay));
        continue;
      }
      ++c.restarts;
      std::printf("[up] restarting %s%s\n", c.name.c_str(), c.restart ? "" : " from its newest checkpoint");
      start(c);
      std::fflush(stdout);
    }
    std::fflush(stdout);
    // The learner's end is looked for more often than the status is printed: the run stops soon after it.
    Child& rank0 = children[2];
    if (Clock::now() >= next_done_check && rank0.metrics_port != 0) {
      // Every pass of the loop (100 ms): on formation change the whole run is ≈ 20 s, and a 500-ms check
      // left ≈ 0.25 s of it to waiting; one scrape of the learner costs well under a millisecond.
      next_done_check = Clock::now() + milliseconds(100);
      if (Value(HttpGet("127.0.0.1", rank0.metrics_port, "/metrics"), "pse_learner_done", 0) >= 1) next_status = Clock::now();
    }
    if (Clock::now() < next_status) continue;
    next_status = Clock::now() + milliseconds(static_cast<int>(1000 * flags.GetDouble("status-period")));
    double steps = 0, min_version = 1e18, max_version = 0, max_lag = 0, waited = 0;
    int actors_ok = 0;
    for (auto& c : children) {
      if (c.metrics_port == 0) c.metrics_port = MetricsPortFromLog(c.log);
      c.body = c.metrics_port ? HttpGet("127.0.0.1", c.metrics_port, "/metrics") : "";
      c.healthy = c.body.find("pse_bus_") != std::string::npos || c.body.find("# TYPE") != std::string::npos;
      if (c.name.rfind("actor", 0) == 0) {
        actors_ok += c.healthy ? 1 : 0;
        steps += Value(c.body, "pse_env_steps_total");
        // A scrape that failed says nothing (not "no episodes"); a restart begins the actor's counts again.
        const auto ended = PrometheusValue(c.body, "pse_episodes_total{actor=\"" + c.name + "\"}");
        const auto sum = PrometheusValue(c.body, "pse_episode_return_sum{actor=\"" + c.name + "\"}");
        if (ended && sum) fleet_return.Observe(c.name, c.restarts, *ended, *sum);
        min_version = std::min(min_version, Value(c.body, "pse_policy_version"));
        max_version = std::max(max_version, Value(c.body, "pse_policy_version"));
        max_lag = std::max(max_lag, Value(c.body, "pse_policy_lag"));
        waited += Value(c.body, "pse_actor_wait_seconds_total{actor=\"" + c.name + "\",cause=\"credit\"}") +
                  Value(c.body, "pse_actor_wait_seconds_total{actor=\"" + c.name + "\",cause=\"weights\"}");
      }
    }
    const Child& replay = children[0];
    const Child& quantifier = children[1];
    const Child& learner = children[2];  // Rank 0.
    bool learners_ok = true;
    std::set<double> checksums;
    for (const auto& c : children) {
      if (!is_learner(c)) continue;
      learners_ok = learners_ok && c.healthy;
      if (auto v = PrometheusValue(c.body, "pse_learner_weights_checksum")) checksums.insert(*v);
    }
    const std::optional<double> mean_return = fleet_return.EndRow();  // The newest 100 episodes, as pse train's.
    const double d = Value(quantifier.body, "pse_symmetry_degree{element=\"all\"}", -1);
    const double l1 = Value(quantifier.body, "pse_lambda{schedule=\"augment\"}", -1);
    const double l2 = Value(quantifier.body, "pse_lambda{schedule=\"loss\"}", -1);
    const double version = Value(learner.body, "pse_learner_iteration", 0);
    // Training's progress against its budget (warm start and earlier learner processes included).
    const double learner_steps = Value(learner.body, "pse_learner_env_steps", 0);
    const double budget = Value(learner.body, "pse_learner_budget_steps", 0);
    const bool training_done = Value(learner.body, "pse_learner_done", 0) >= 1;
    const bool imitating = Value(learner.body, "pse_learner_imitating", 0) >= 1;
    char progress[64] = "";
    if (budget > 0) std::snprintf(progress, sizeof(progress), " (%.0f%% of %.0f steps)", 100 * std::min(1.0, learner_steps / budget), budget);
    if (imitating) std::snprintf(progress + std::strlen(progress), sizeof(progress) - std::strlen(progress), ", imitating the demonstrator");
    const double rate = elapsed > last_time ? (steps - last_steps) / (elapsed - last_time) : 0;
    // What the learners trained on, and the share of the actors' work that went unused.
    double trained = 0;
    for (const auto& c : children) {
      if (is_learner(c)) trained += Value(c.body, "pse_learner_trained_steps_total");
    }
    const double trained_rate = elapsed > last_time ? (trained - last_trained) / (elapsed - last_time) : 0;
    const double received = Value(replay.body, "pse_replay_steps_total{entry=\"received\"}");
    const double stale_steps = Value(replay.body, "pse_replay_steps_total{entry=\"dropped_stale\"}");
    const double dropped_steps = stale_steps + Value(replay.body, "pse_replay_steps_total{entry=\"dropped_full\"}") +
                                 Value(replay.body, "pse_replay_steps_total{entry=\"rejected\"}");
    const double stale_share = received > 0 ? stale_steps / received : 0;
    const double dropped_share = received > 0 ? dropped_steps / received : 0;
    // Where rank 0's time went since its last reading: waiting for a batch (the actors are behind) or
    // updating. None across a failed scrape or a restart.
    const std::optional<LearnerPhases> phases = ReadLearnerPhases(learner.body, elapsed, learner.restarts);
    const std::optional<PhaseShares> shares =
        phases && last_phases ? SharesBetween(*last_phases, *phases) : std::nullopt;
    if (phases) last_phases = phases;
    char waits[48] = "", share_cells[64] = ",";  // Empty cells: not known for this row.
    if (shares) {
      std::snprintf(waits, sizeof(waits), " (learner waits %.0f%%)", 100 * shares->wait);
      std::snprintf(share_cells, sizeof(share_cells), "%g,%g", shares->wait, shares->update);
    }
    last_steps = steps;
    last_trained = trained;
    last_time = elapsed;
    if (actors == 0) min_version = 0;
    // Ranks may be one update apart when scraped; a lasting difference is a fault.
    const std::string ranks = learners > 1 ? " (" + std::to_string(learners) + " ranks, " +
                                                 (checksums.size() <= 1 ? "weights agree" : "weights differ") + ")"
                                           : "";
    // An actor on a version the learner has not made: forged weights got through (scrapes are
    // ms apart, hence the slack).
    std::string gave_up;  // Children not restarted any more, with their last errors.
    for (const auto& c : children) {
      if (!c.gave_up.empty()) gave_up += " | " + c.name + " stopped after crash-looping: " + c.gave_up;
    }
    const std::string anomaly =
        max_version > version + 50 ? " | ANOMALY: an actor runs v" + std::to_string(static_cast<uint64_t>(max_version)) +
                                         ", ahead of the learner"
                                   : "";
    // The newest evaluated weights' mode (config.eval): what a robot would run.
    const double eval_version = Value(learner.body, "pse_eval_version", 0);
    const double eval_success = Value(learner.body, "pse_eval{measure=\"success\"}", -1);
    const double eval_risky = Value(learner.body, "pse_eval{measure=\"risky\"}", -1);
    char mode[96] = "";
    if (eval_success >= 0) {  // Measured at least once (version 0 too: a warm start's weights).
      std::snprintf(mode, sizeof(mode), " | mode v%.0f: success %.2f", eval_version, eval_success);
      if (eval_risky >= 0) std::snprintf(mode + std::strlen(mode), sizeof(mode) - std::strlen(mode), " risky %.3f", eval_risky);
    }
    std::printf("[up] %5.0fs | %.0f env steps | %.0f steps/s, %.0f trained/s%s, %.1f%% dropped | return %s%s | "
                "D %.4f λ1 %.3f λ2 %.3f | learner v%.0f%s | lag %.0f | replay %s quantifier %s learner %s%s actors %d/%d%s%s\n",
                elapsed, steps, rate, trained_rate, waits, 100 * dropped_share, train::ReturnText(mean_return).c_str(), mode, d, l1, l2,
                version, progress, max_lag,
                replay.healthy ? "ok" : "--", quantifier.healthy ? "ok" : "--", learners_ok ? "ok" : "--", ranks.c_str(),
                actors_ok, actors, anomaly.c_str(), gave_up.c_str());
    std::fflush(stdout);
    csv << elapsed << ',' << steps << ',' << rate << ',' << train::ReturnCell(mean_return) << ',' << d << ',' << l1
        << ',' << l2 << ',' << version << ',' << min_version << ',' << max_lag << ',' << replay.healthy << ','
        << quantifier.healthy << ',' << learners_ok << ',' << actors_ok << ','
        << Value(replay.body, "pse_replay_size{unit=\"chunks\"}", 0) << ',' << trained << ',' << trained_rate << ','
        << stale_share << ',' << dropped_share << ',' << waited << ',' << eval_version << ',' << eval_success << ','
        << eval_risky << ',' << learner_steps << ',' << train::ReturnCell(mean_return, agents) << ',' << share_cells
        << '\n';
    csv.flush();
    if (training_done) {
      const std::string newest = learner::FindReadableCheckpoint(out + "/checkpoints");
      std::printf("[up] training done: the learner trained on %.0f env steps (budget %.0f) and stopped at v%.0f; "
                  "newest checkpoint %s\n[up] its mode on unseen episodes: %s/pse eval --weights %s --config %s "
                  "--episodes 100 --seed 1000\n",
                  learner_steps, budget, version, newest.c_str(), bin.c_str(), newest.c_str(), config_path.c_str());
      std::fflush(stdout);
      break;
    }
  }
  std::printf("[up] stopping %zu processes\n", children.size());
  std::fflush(stdout);
  for (auto& c : children) c.process->Signal(SIGTERM);
  for (auto& c : children) {
    const int code = c.process->Stop(milliseconds(8000));
    std::printf("[up] %s (pid %d) stopped, status %d\n", c.name.c_str(), c.process->pid(), code);
  }
  std::printf("[up] done; status in %s/status.csv\n", out.c_str());
  return exit_code;
}

int Status(const Args& args) {
  Flags flags("pse status",
              "Joins a run's weights and symmetry topics (late joiners get the newest sample at once)\n"
              "and prints the learner's version and the quantifier's estimate. Weights pass the gate\n"
              "actors use (epoch and version checks): what it refused is shown, not believed.");
  flags.String("config", "configs/formation_change.pbtxt", "experiment config (for the DDS domain)")
      .String("run", "", "run id (default: the config's)")
      .Double("wait", 5.0, "seconds to wait for the topics")
      .Double("listen", 0.5, "seconds to go on listening once both arrived (strays and forgeries show)")
      .String("security-dir", SecurityDirFromEnvironment(),
              "DDS Security material; joins as role observer (default: $PSE_SECURITY_DIR, else the config's)");
  if (!flags.Parse(args)) return 0;
  proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
  if (!flags.GetString("run").empty()) config.set_run_id(flags.GetString("run"));
  UseSecurityDir(flags.GetString("security-dir"), &config);
  bus::Participant participant(bus::BusOptionsFromConfig(config, "observer"));
  rollout::GatedWeightsReader weights(participant, config);
  bus::Subscriber<proto::SymmetryEstimate> symmetry(participant, bus::topics::kSymmetry);
  std::optional<proto::SymmetryEstimate> s;
  auto deadline = Clock::now() + milliseconds(static_cast<int>(1000 * flags.GetDouble("wait")));
  bool both = false;
  while (Clock::now() < deadline) {
    // Waiting on the weights only: a snapshot is taken as it arrives, before the
    // next replaces it in the reader's history of one (a stray is not missed).
    weights.Listen(milliseconds(50));
    if (auto x = symmetry.TakeLatest(milliseconds(0))) s = x;
    if (!both && weights.newest() && s) {
      both = true;
      deadline = std::min(deadline, Clock::now() + milliseconds(static_cast<int>(1000 * flags.GetDouble("listen"))));
    }
  }
  const std::optional<proto::WeightsSnapshot>& w = weights.newest();
  std::printf("run '%s': ", config.run_id().c_str());
  if (w) {
    std::printf("learner version %llu", static_cast<unsigned long long>(w->version()));
  } else {
    std::printf("no weights yet");
  }
  if (s) {
    std::printf(" | D %.4f ± %.4f (%llu samples) λ1 %.3f λ2 %.3f at k %llu, %s, bound %.3g\n", s->d_mean(), s->d_std(),
                static_cast<unsigned long long>(s->sample_count()), s->lambda_augment(), s->lambda_loss(),
                static_cast<unsigned long long>(s->learner_iteration()), proto::SymmetryRegime_Name(s->regime()).c_str(),
                s->bound());
  } else {
    std::printf(" | no symmetry estimate yet\n");
  }
  if (!weights.refused().empty()) std::printf("weights %s\n", weights.RefusalSummary().c_str());
  return w || s ? 0 : 1;
}

}  // namespace pse::tools
