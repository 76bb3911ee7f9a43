// pse soak: runs `pse up` untouched for --minutes and samples every service's
// vitals — resident memory, threads, open file descriptors, DDS readers and
// writers — every --sample-every seconds. At the end it prints, per service,
// the values once warmed up and at the end, the resident memory's slope after
// the warm-up (least squares), checks them against the stated bounds and
// prints one JSON line (docs/operations.md, "Soak").
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "core/config/config.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/service.h"
#include "tools/commands.h"
#include "tools/up_watch.h"

namespace pse::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// One scrape of one service.
struct Vitals {
  double t_s = 0;
  double rss_mib = 0, threads = 0, open_fds = 0, dds_endpoints = 0;
};

std::optional<Vitals> ReadVitals(const std::string& body, double t_s) {
  const auto rss = PrometheusValue(body, "pse_process_resident_bytes");
  const auto threads = PrometheusValue(body, "pse_process_threads");
  const auto fds = PrometheusValue(body, "pse_process_open_fds");
  if (!rss || !threads || !fds) return std::nullopt;
  return Vitals{t_s, *rss / (1024.0 * 1024.0), *threads, *fds, PrometheusSum(body, "pse_bus_endpoints").value_or(0)};
}

// Least-squares slope of rss over time, MiB per hour; 0 for fewer than two samples.
double RssSlopePerHour(const std::vector<Vitals>& v) {
  if (v.size() < 2) return 0;
  double mt = 0, mr = 0;
  for (const Vitals& x : v) mt += x.t_s, mr += x.rss_mib;
  mt /= static_cast<double>(v.size());
  mr /= static_cast<double>(v.size());
  double stt = 0, str = 0;
  for (const Vitals& x : v) stt += (x.t_s - mt) * (x.t_s - mt), str += (x.t_s - mt) * (x.rss_mib - mr);
  return stt > 0 ? 3600.0 * str / stt : 0;
}

struct Bounds {
  double rss_slope_mib_per_hour = 0;
  double handle_growth = 0;  // Threads, open fds: at most this many more at the end than once warmed up.
};

// The JSON of one service's samples after the warm-up, and whether it kept the bounds.
bool ServiceReport(const std::vector<Vitals>& after_warmup, int restarts, const Bounds& bounds, std::ostream& j) {
  const Vitals& first = after_warmup.front();
  const Vitals& last = after_warmup.back();
  const double slope = RssSlopePerHour(after_warmup);
  double rss_max = 0;
  for (const Vitals& v : after_warmup) rss_max = std::max(rss_max, v.rss_mib);
  const bool ok = restarts == 0 && slope <= bounds.rss_slope_mib_per_hour &&
                  last.threads - first.threads <= bounds.handle_growth &&
                  last.open_fds - first.open_fds <= bounds.handle_growth && last.dds_endpoints == first.dds_endpoints;
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "{\"within_bounds\": %s, \"restarts\": %d, \"samples\": %zu, \"rss_mib\": [%.1f, %.1f], "
                "\"rss_max_mib\": %.1f, \"rss_slope_mib_per_hour\": %.2f, \"threads\": [%.0f, %.0f], "
                "\"open_fds\": [%.0f, %.0f], \"dds_endpoints\": [%.0f, %.0f]}",
                ok ? "true" : "false", restarts, after_warmup.size(), first.rss_mib, last.rss_mib, rss_max, slope,
                first.threads, last.threads, first.open_fds, last.open_fds, first.dds_endpoints, last.dds_endpoints);
  j << buf;
  return ok;
}

}  // namespace

int Soak(const Args& args) {
  Flags flags("pse soak --config C --minutes M --actors N",
              "Runs `pse up` for --minutes without interfering and samples every service's resident\n"
              "memory, threads, open file descriptors and DDS readers and writers (their /metrics)\n"
              "every --sample-every seconds, into OUT/vitals.csv. Then stops the run and prints one JSON\n"
              "line: per service the values once warmed up and at the end and the resident memory's\n"
              "least-squares slope after the warm-up, each checked against the bounds: no restart, RSS\n"
              "slope at most --rss-slope-bound MiB per hour, threads and fds at most --handle-growth more,\n"
              "DDS endpoints unchanged; and no process left behind. Exits 1 if a bound fails.");
  flags.String("config", "configs/navigation.pbtxt", "experiment config")
      .Double("minutes", 30.0, "minutes to run")
      .Int("actors", 4, "actor processes")
      .Double("sample-every", 10.0, "seconds between samples")
      .Double("warmup-minutes", -1, "minutes not held to the bounds (default: a sixth of the run, at most 5)")
      .Double("rss-slope-bound", 32.0, "MiB per hour each service's resident memory may grow after the warm-up")
      .Int("handle-growth", 4, "threads and open fds each service may gain after the warm-up")
      .String("out", "", "output folder (default: runs/soak)");
  if (!flags.Parse(args)) return 0;
  const proto::ExperimentConfig config = config::LoadConfig(flags.GetString("config"));
  const std::string out = flags.GetString("out").empty() ? "runs/soak" : flags.GetString("out");
  const double minutes = flags.GetDouble("minutes"), every = flags.GetDouble("sample-every");
  if (minutes <= 0 || every <= 0) throw Error("--minutes and --sample-every must be positive");
  const double warmup_s =
      60 * (flags.GetDouble("warmup-minutes") >= 0 ? flags.GetDouble("warmup-minutes") : std::min(5.0, minutes / 6));
  if (warmup_s >= 60 * minutes) throw Error("--warmup-minutes must be shorter than --minutes");
  const Bounds bounds{flags.GetDouble("rss-slope-bound"), static_cast<double>(flags.GetInt("handle-growth"))};
  fs::remove_all(out + "/up");
  fs::create_directories(out);
  const std::string run = config.run_id() + "-soak-" + std::to_string(::getpid());
  ChildProcess up({SelfExecutable(), "up", "--config", flags.GetString("config"), "--actors",
                   std::to_string(flags.GetInt("actors")), "--out", out + "/up", "--run", run, "--status-period", "10",
                   "--steps", "0"},
                  SpawnOptions::CapturingStdout());
  std::printf("[soak] pse up (pid %d), run '%s', %.1f min (the first %.1f warm-up), a sample every %.0f s; output in %s\n",
              up.pid(), run.c_str(), minutes, warmup_s / 60, every, out.c_str());
  std::fflush(stdout);
  std::ofstream csv(out + "/vitals.csv");
  csv << "t_s,service,rss_mib,threads,open_fds,dds_endpoints\n";
  UpWatch watch;
  std::map<std::string, std::vector<Vitals>> samples;
  const auto begin = Clock::now();
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - begin).count(); };
  const auto pump = [&](milliseconds wait) {
    std::string line;
    if (up.ReadLine(&line, wait)) watch.Record(line);
  };
  InstallStopHandlers();
  double next_sample = 0, next_progress = 60;
  while (seconds() < 60 * minutes && !StopRequested() && up.running()) {
    pump(milliseconds(100));
    if (seconds() < next_sample) continue;
    const double t = seconds();
    next_sample = t + every;
    watch.Scrape([&](const std::string& name, Incarnation& inc) {
      const auto v = ReadVitals(inc.last_body, t);
      if (!v) return;
      samples[name].push_back(*v);
      csv << t << ',' << name << ',' << v->rss_mib << ',' << v->threads << ',' << v->open_fds << ','
          << v->dds_endpoints << '\n';
    });
    csv.flush();
    if (t >= next_progress) {
      next_progress += 60;
      std::printf("[soak] %4.1f/%.0f min |", t / 60, minutes);
      for (const auto& [name, v] : samples) {
        std::printf(" %s %.0f MiB %.0f thr %.0f fds %.0f dds |", name.c_str(), v.back().rss_mib, v.back().threads,
                    v.back().open_fds, v.back().dds_endpoints);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  const bool ran_through = up.running();
  up.Signal(SIGTERM);
  const auto stop_until = Clock::now() + std::chrono::seconds(60);
  while (up.running() && Clock::now() < stop_until) pump(milliseconds(100));
  if (up.running()) up.Stop(milliseconds(1000));
  std::this_thread::sleep_for(milliseconds(500));
  const int left = watch.LeftBehind();
  bool ok = ran_through && left == 0 && !samples.empty();
  std::ostringstream services;
  bool first = true;
  for (const auto& [name, all] : samples) {
    std::vector<Vitals> after;
    for (const Vitals& v : all) {
      if (v.t_s >= warmup_s) after.push_back(v);
    }
    services << (first ? "" : ", ") << '"' << name << "\": ";
    first = false;
    if (after.size() < 2) {
      services << "{\"within_bounds\": false, \"samples\": " << after.size() << "}";
      ok = false;
      continue;
    }
    ok = ServiceReport(after, static_cast<int>(watch.Incarnations(name).size()) - 1, bounds, services) && ok;
  }
  std::ostringstream j;
  j << "{\"bounds_hold\": " << (ok ? "true" : "false") << ", \"minutes\": " << minutes
    << ", \"warmup_minutes\": " << warmup_s / 60 << ", \"bounds\": {\"rss_slope_mib_per_hour\": "
    << bounds.rss_slope_mib_per_hour << ", \"handle_growth\": " << bounds.handle_growth
    << ", \"dds_endpoints\": \"unchanged\"}, \"services\": {" << services.str()
    << "}, \"ran_through\": " << (ran_through ? "true" : "false") << ", \"processes_left_behind\": " << left << "}";
  const std::string report = j.str();
  std::printf("[soak] done after %.0f s\n%s\n", seconds(), report.c_str());
  return ok ? 0 : 1;
}

}  // namespace pse::tools
