// pse chaos: runs `pse up`, SIGKILLs a random service at random moments (both
// drawn from --seed), lets `pse up` restart it, and at the end checks and
// prints the run's invariants as JSON (docs/operations.md, "Chaos").
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "core/config/config.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/flags.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/service.h"
#include "learner/checkpoint/checkpoint_files.h"
#include "replay/table_log.h"
#include "tools/commands.h"
#include "tools/up_watch.h"

namespace pse::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// The replay ledger of one scrape (replay/ledger.h): chunks on-policy,
// episodes off-policy (where `restored` joins `received` on the left); nullopt
// if absent.
struct LedgerScrape {
  double received = 0, accounted = 0, queued = 0, duplicate = 0;
};
std::optional<LedgerScrape> ReadLedger(const std::string& body) {
  const bool episodes = PrometheusValue(body, "pse_replay_ledger_episodes{entry=\"received\"}").has_value();
  const std::string family = episodes ? "pse_replay_ledger_episodes" : "pse_replay_ledger_chunks";
  const auto entry = [&](const char* name) {
    return PrometheusValue(body, family + "{entry=\"" + name + "\"}");
  };
  const auto received = entry("received");
  if (!received) return std::nullopt;
  LedgerScrape l;
  l.received = *received + entry("restored").value_or(0);
  const std::vector<const char*> accounted =
      episodes ? std::vector<const char*>{"rejected", "duplicate", "overflow", "evicted", "stored", "waiting"}
               : std::vector<const char*>{"rejected", "dropped_stale", "dropped_full", "served", "lost_unsent", "queued"};
  for (const char* e : accounted) l.accounted += entry(e).value_or(0);
  l.queued = entry(episodes ? "waiting" : "queued").value_or(0);
  l.duplicate = entry("duplicate").value_or(0);
  return l;
}

struct LearnerKill {
  double at_s = 0;
  double version_before = 0;  // Read just before the kill.
  double resumed_at = -1;     // The version the next incarnation resumed at (its log).
};

class ChaosRun {
 public:
  // checkpoint_versions: the learner's versions between two checkpoints.
  ChaosRun(std::string out, int checkpoint_versions)
      : out_(std::move(out)), checkpoint_versions_(checkpoint_versions) {}

  // Reads what `pse up` printed: started services and their logs.
  void Record(const std::string& line) {
    if (watch_.Record(line) == "learner" && !learner_kills_.empty() && learner_kills_.back().resumed_at < 0) {
      awaiting_resume_ = true;
    }
  }

  // Scrapes every current service once and checks what can be checked now.
  void Scrape() {
    watch_.Scrape([this](const std::string& name, Incarnation& inc) {
      const double peak = PrometheusValue(inc.last_body, "pse_process_peak_resident_bytes").value_or(0);
      const std::string role = RoleOf(name);
      peak_rss_mib_[role] = std::max(peak_rss_mib_[role], peak / (1024.0 * 1024.0));
      if (name == "learner") ObserveLearner(inc.last_body, inc.log);
      if (name == "replay") {
        if (const auto ledger = ReadLedger(inc.last_body)) {
          ++ledger_scrapes_;
          if (ledger->received != ledger->accounted) ++ledger_unbalanced_;
        }
      }
    });
  }

  // The services that may be killed now (the learner only once it has a
  // checkpoint to resume from: without one `pse up` ends the run by design).
  // Roles not killed yet come first, so that a short run still kills each
  // of learner, replay, quantifier and an actor.
  std::vector<std::string> Killable() const {
    std::vector<std::string> names, fresh;
    const bool checkpointed = !learner::NewestCheckpoint(out_ + "/checkpoints").empty();
    for (const auto& [name, inc] : watch_.current()) {
      if (inc.killed || inc.port == 0) continue;
      if (name == "learner" && (!checkpointed || awaiting_resume_)) continue;
      names.push_back(name);
      if (kills_.count(RoleOf(name)) == 0) fresh.push_back(name);
    }
    return fresh.empty() ? names : fresh;
  }

  void Kill(const std::string& name, double now_s) {
    Incarnation& inc = watch_.current().at(name);
    double version_before_kill = learner_version_;
    if (name == "learner") {  // As close to the kill as we can read it.
      try {
        version_before_kill = PrometheusValue(HttpGet("127.0.0.1", inc.port, "/metrics", 2), "pse_learner_iteration")
                                  .value_or(learner_version_);
      } catch (const Error&) {
      }
      highest_version_ = std::max(highest_version_, version_before_kill);
    }
    ::kill(inc.pid, SIGKILL);
    inc.killed = true;
    ++kills_[RoleOf(name)];
    if (name == "learner") learner_kills_.push_back({now_s, version_before_kill, -1});
    if (name == "replay") {
      if (const auto ledger = ReadLedger(inc.last_body)) lost_queued_at_kill_ += ledger->queued;
    }
    std::printf("[chaos] %6.1fs killed %s (pid %d)\n", now_s, name.c_str(), inc.pid);
    std::fflush(stdout);
  }

  bool AllHealthy() const { return watch_.AllHealthy(); }

  std::string Report(bool healthy, bool left_behind_none, int left_behind) const {
    // Sum the replay's ledger over its incarnations (the last scrape of each).
    double received = 0, accounted = 0, duplicates = 0;
    const std::vector<Incarnation> replays = watch_.Incarnations("replay");
    for (const Incarnation& inc : replays) {
      if (const auto ledger = ReadLedger(inc.last_body)) {
        received += ledger->received;
        accounted += ledger->accounted;
        duplicates += ledger->duplicate;
      }
    }
    // Off-policy: each restarted replay holds at least its predecessor's last save.
    int table_restarts = 0, table_shortfalls = 0;
    for (size_t i = 1; i < replays.size(); ++i) {
      // The table across one restart, from the two incarnations' logs.
      const int saved = replay::LastSavedEpisodes(ReadWholeFile(replays[i - 1].log).value_or(""));
      if (saved < 0) continue;  // On-policy, or killed before its first save.
      ++table_restarts;
      if (replay::ResumedEpisodes(ReadWholeFile(replays[i].log).value_or("")) < saved) ++table_shortfalls;
    }
    int unreadable = 0, checkpoints = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out_ + "/checkpoints", ec)) {
      if (e.path().extension() != ".pb") continue;
      ++checkpoints;
      try {
        learner::ReadCheckpoint(e.path().string());
      } catch (const Error&) {
        ++unreadable;
      }
    }
    bool progress_kept = true;
    double worst_loss = 0;
    for (const LearnerKill& k : learner_kills_) {
      if (k.resumed_at < 0) {
        progress_kept = false;
        continue;
      }
      worst_loss = std::max(worst_loss, k.version_before - k.resumed_at);
      progress_kept = progress_kept && k.version_before - k.resumed_at <= MaxLoss();
    }
    const bool ledger_ok = ledger_unbalanced_ == 0 && ledger_scrapes_ > 0;
    const bool ok = healthy && progress_kept && max_backwards_ <= MaxLoss() && unreadable == 0 && ledger_ok &&
                    table_shortfalls == 0 && left_behind_none;
    std::ostringstream j;
    j << "{\"invariants_hold\": " << (ok ? "true" : "false") << ", \"all_services_healthy\": " << Bool(healthy)
      << ", \"kills\": {";
    bool first = true;
    for (const auto& [role, n] : kills_) j << (first ? "" : ", ") << '"' << role << "\": " << n, first = false;
    j << "}, \"learner\": {\"restarts_resumed\": " << Bool(progress_kept) << ", \"kills\": " << learner_kills_.size()
      << ", \"checkpoint_versions\": " << checkpoint_versions_
      << ", \"worst_versions_lost\": " << Count(worst_loss) << ", \"max_version_backwards\": " << Count(max_backwards_)
      << ", \"final_version\": " << Count(learner_version_) << "}, \"checkpoints\": {\"files\": " << checkpoints
      << ", \"unreadable\": " << unreadable << "}, \"replay_ledger\": {\"balanced_every_scrape\": " << Bool(ledger_ok)
      << ", \"scrapes\": " << ledger_scrapes_ << ", \"unbalanced_scrapes\": " << ledger_unbalanced_
      << ", \"received\": " << Count(received) << ", \"accounted\": " << Count(accounted)
      << ", \"queued_when_killed\": " << Count(lost_queued_at_kill_) << ", \"duplicates_refused\": " << Count(duplicates)
      << "}, \"replay_table\": {\"restarts_after_a_save\": " << table_restarts
      << ", \"kept_every_save\": " << Bool(table_shortfalls == 0) << ", \"shortfalls\": " << table_shortfalls
      << "}, \"processes_left_behind\": " << left_behind
      << ", \"peak_rss_mib\": {";
    first = true;
    for (const auto& [role, mib] : peak_rss_mib_) {
      j << (first ? "" : ", ") << '"' << role << "\": " << static_cast<int>(mib + 0.5);
      first = false;
    }
    j << "}}";
    return j.str();
  }

  int LeftBehind() const { return watch_.LeftBehind(); }
  double learner_version() const { return learner_version_; }

 private:
  static const char* Bool(bool b) { return b ? "true" : "false"; }
  // Counts print as whole numbers (a double's default 6 digits would round them).
  static long long Count(double x) { return static_cast<long long>(std::llround(x)); }
  // One checkpoint interval, plus the one update that may finish between the
  // last read of the version and the signal.
  double MaxLoss() const { return checkpoint_versions_ + 1; }

  // The learner's version, and after a restart the version it resumed at,
  // from its log (a scrape would come too late: it trains on at once).
  // Until its log says it resumed, a restarted learner's gauge still reads 0
  // (its metrics answer while it loads the checkpoint): not a version. The
  // service logs this line once the gauge holds the resumed version.
  void ObserveLearner(const std::string& body, const std::string& log) {
    if (awaiting_resume_) {
      static const std::regex resumed(R"(learner: resumed at version (\d+), checkpoints in)");
      std::smatch m;
      const std::string text = ReadWholeFile(log).value_or("");
      if (!std::regex_search(text, m, resumed)) return;
      learner_kills_.back().resumed_at = std::stod(m[1]);
      max_backwards_ = std::max(max_backwards_, highest_version_ - learner_kills_.back().resumed_at);
      awaiting_resume_ = false;
      return;  // The next scrape reads the resumed gauge.
    }
    const auto v = PrometheusValue(body, "pse_learner_iteration");
    if (!v) return;
    max_backwards_ = std::max(max_backwards_, highest_version_ - *v);
    highest_version_ = std::max(highest_version_, *v);
    learner_version_ = *v;
  }

  const std::string out_;
  const int checkpoint_versions_;
  UpWatch watch_;
  std::map<std::string, int> kills_;
  std::map<std::string, double> peak_rss_mib_;
  std::vector<LearnerKill> learner_kills_;
  bool awaiting_resume_ = false;
  double learner_version_ = 0, highest_version_ = 0, max_backwards_ = 0;
  int ledger_scrapes_ = 0, ledger_unbalanced_ = 0;
  double lost_queued_at_kill_ = 0;
};

}  // namespace

int Chaos(const Args& args) {
  Flags flags("pse chaos --config C --minutes M --actors N --seed S",
              "Runs `pse up` and SIGKILLs a random service (learner, replay, quantifier or an actor)\n"
              "at random moments, both drawn from --seed; `pse up` restarts it. Then waits until every\n"
              "service is back, stops the run and prints the invariants as one JSON line: all\n"
              "services healthy; the learner never lost more than one checkpoint interval of\n"
              "versions at a restart nor went further back; every checkpoint reads; the replay's\n"
              "ledger (chunks, or off-policy episodes) balanced at every scrape; an off-policy replay\n"
              "restarted with at least its last save's episodes; no process left behind; peak RSS per service.\n"
              "Exits 1 if an invariant fails.");
  flags.String("config", "configs/tiny.pbtxt", "experiment config")
      .Double("minutes", 2.0, "minutes of killing")
      .Int("actors", 3, "actor processes")
      .Int("seed", 1, "seed of the kill schedule")
      .Double("mean-interval", 15.0, "mean seconds between kills (uniform in 0.5–1.5× this)")
      .String("out", "", "output folder (default: runs/chaos-SEED)");
  if (!flags.Parse(args)) return 0;
  const proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
  const std::string out = flags.GetString("out").empty() ? "runs/chaos-" + std::to_string(flags.GetInt("seed"))
                                                         : flags.GetString("out");
  fs::remove_all(out + "/up");
  fs::create_directories(out);
  const double minutes = flags.GetDouble("minutes"), mean = flags.GetDouble("mean-interval");
  if (minutes <= 0 || mean <= 0) throw Error("--minutes and --mean-interval must be positive");
  const std::string run = config.run_id() + "-chaos-" + std::to_string(::getpid());
  ChildProcess up({SelfExecutable(), "up", "--config", flags.GetString("config"), "--actors",
                   std::to_string(flags.GetInt("actors")), "--out", out + "/up", "--run", run, "--status-period", "2",
                   "--steps", "0"},
                  SpawnOptions::CapturingStdout());
  // Versions between the learner's checkpoints: MAPPO's version is its iteration, an
  // off-policy learner's its update, of which it checkpoints every publish_every ×
  // checkpoint_every (learner/learner_loop.cc).
  const uint32_t checkpoint_versions =
      config.services().checkpoint_every() *
      (config.algorithm() == proto::MAPPO ? 1u : std::max(1u, config.off_policy().publish_every()));
  ChaosRun chaos(out + "/up", static_cast<int>(checkpoint_versions));
  std::mt19937_64 rng(static_cast<uint64_t>(flags.GetInt("seed")));
  std::uniform_real_distribution<double> interval(0.5 * mean, 1.5 * mean);
  const auto begin = Clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - begin).count(); };
  double next_kill = interval(rng), next_scrape = 0;
  std::printf("[chaos] pse up (pid %d), run '%s', %.1f min of kills, every %.0f–%.0f s, seed %lld; output in %s\n",
              up.pid(), run.c_str(), minutes, 0.5 * mean, 1.5 * mean, static_cast<long long>(flags.GetInt("seed")),
              out.c_str());
  std::fflush(stdout);
  InstallStopHandlers();
  const auto pump = [&](milliseconds wait) {
    std::string line;
    if (up.ReadLine(&line, wait)) chaos.Record(line);
  };
  while (seconds() < 60 * minutes && !StopRequested()) {
    pump(milliseconds(100));
    if (seconds() >= next_scrape) {
      chaos.Scrape();
      next_scrape = seconds() + 1.0;
    }
    if (seconds() < next_kill) continue;
    const std::vector<std::string> targets = chaos.Killable();
    if (!targets.empty()) chaos.Kill(targets[rng() % targets.size()], seconds());
    next_kill = seconds() + interval(rng);
  }
  // Every service back: restarted, answering, and the learner past its resume.
  bool healthy = false;
  const auto settle = Clock::now() + std::chrono::seconds(90);
  while (Clock::now() < settle && !healthy) {
    for (int i = 0; i < 10; ++i) pump(milliseconds(100));
    chaos.Scrape();
    healthy = chaos.AllHealthy();
  }
  for (int i = 0; i < 20; ++i) pump(milliseconds(100));
  chaos.Scrape();
  up.Signal(SIGTERM);
  const auto stop_until = Clock::now() + std::chrono::seconds(60);
  while (up.running() && Clock::now() < stop_until) pump(milliseconds(100));
  if (up.running()) up.Stop(milliseconds(1000));
  std::this_thread::sleep_for(milliseconds(500));
  const int left = chaos.LeftBehind();
  const std::string report = chaos.Report(healthy, left == 0, left);
  std::printf("[chaos] done after %.0f s, learner at v%.0f\n%s\n", seconds(), chaos.learner_version(), report.c_str());
  return report.find("\"invariants_hold\": true") != std::string::npos ? 0 : 1;
}

}  // namespace pse::tools
