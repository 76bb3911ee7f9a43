// A real Prometheus (Debian's package) scraping a short `pse up` on loopback,
// with the repository's scrape config (deploy/prometheus/prometheus.yml)
// rewritten to the ports this run's services bound. Asserted through
// Prometheus's HTTP API, as Grafana would read it: every service is up, D, λ
// and the env-step counter have samples from the services that export them,
// and every query of the Grafana dashboard is valid PromQL.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/file_io.h"
#include "core/free_port.h"
#include "core/http_get.h"
#include "core/process.h"
#include "core/service.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

namespace fs = std::filesystem;
using google::protobuf::Struct;
using google::protobuf::Value;
using std::chrono::milliseconds;

constexpr char kPrometheus[] = "/usr/bin/prometheus";

std::string UrlEncode(const std::string& s) {
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '_' || c == '-' || c == '.' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// The repository's scrape config with every job's targets replaced by the
// loopback ports its services printed, and a 1 s interval (the test's only knob).
std::string RewrittenScrapeConfig(const std::map<std::string, std::vector<uint16_t>>& ports) {
  YAML::Node config = YAML::LoadFile(testing::SourcePath("deploy/prometheus/prometheus.yml"));
  config["global"]["scrape_interval"] = "1s";
  config["global"]["evaluation_interval"] = "1s";
  for (YAML::Node job : config["scrape_configs"]) {
    const std::string name = job["job_name"].as<std::string>();
    YAML::Node targets(YAML::NodeType::Sequence);
    for (uint16_t p : ports.at(name)) targets.push_back("127.0.0.1:" + std::to_string(p));
    job.remove("dns_sd_configs");
    YAML::Node static_config;
    static_config["targets"] = targets;
    YAML::Node list(YAML::NodeType::Sequence);
    list.push_back(static_config);
    job["static_configs"] = list;
  }
  YAML::Emitter out;
  out << config;
  return out.c_str();
}

class PrometheusApi {
 public:
  explicit PrometheusApi(uint16_t port) : port_(port) {}
  // The result vector of an instant query; *ok is false for a failed query.
  std::vector<Value> Query(const std::string& promql, bool* ok = nullptr, std::string* error = nullptr) const {
    const std::string body = HttpGet("127.0.0.1", port_, "/api/v1/query?query=" + UrlEncode(promql));
    Struct response;
    const bool parsed = google::protobuf::util::JsonStringToMessage(body, &response).ok();
    const bool success = parsed && response.fields().count("status") &&
                         response.fields().at("status").string_value() == "success";
    if (ok) *ok = success;
    if (error) *error = body;
    if (!success) return {};
    const auto& result = response.fields().at("data").struct_value().fields().at("result").list_value().values();
    return {result.begin(), result.end()};
  }
  // Label `label` of every series the query returns.
  std::set<std::string> Labels(const std::string& promql, const std::string& label) const {
    std::set<std::string> out;
    for (const Value& series : Query(promql)) {
      const auto& metric = series.struct_value().fields().at("metric").struct_value().fields();
      if (metric.count(label)) out.insert(metric.at(label).string_value());
    }
    return out;
  }

 private:
  uint16_t port_;
};

std::vector<std::string> DashboardQueries() {
  Struct dashboard;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(
                  ReadWholeFile(testing::SourcePath("deploy/grafana/dashboards/pse.json")).value_or(""), &dashboard)
                  .ok());
  std::vector<std::string> queries;
  for (const auto& p : dashboard.fields().at("panels").list_value().values()) {
    const auto& panel = p.struct_value().fields();
    if (!panel.count("targets")) continue;
    for (const auto& t : panel.at("targets").list_value().values()) {
      queries.push_back(t.struct_value().fields().at("expr").string_value());
    }
  }
  return queries;
}

TEST(PrometheusTest, ScrapesEveryServiceOfARunAndAnswersTheDashboardsQueries) {
  ASSERT_TRUE(fs::exists(kPrometheus)) << "Debian package prometheus is missing (make deps installs it)";
  const std::string run = "prom-" + std::to_string(::getpid());
  const std::string out = ::testing::TempDir() + "/" + run;
  fs::remove_all(out);
  ChildProcess up({testing::BinaryPath("pse"), "up", "--config", testing::SourcePath("configs/tiny.pbtxt"), "--actors",
                   "2", "--duration", "120", "--steps", "0", "--out", out, "--run", run},
                  SpawnOptions::CapturingStdout());
  // The services bind free ports (tiny.pbtxt: port 0) and print them into their logs.
  const std::map<std::string, std::vector<std::string>> logs = {
      {"replay", {"replay"}}, {"quantifier", {"quantifier"}}, {"learner", {"learner"}}, {"actor", {"actor-0", "actor-1"}}};
  std::map<std::string, std::vector<uint16_t>> ports;
  ASSERT_TRUE(testing::WaitUntil(
      [&] {
        ports.clear();
        for (const auto& [job, names] : logs) {
          for (const auto& n : names) {
            const uint16_t p = MetricsPortFromLog(out + "/logs/" + n + ".log");
            if (p == 0) return false;
            ports[job].push_back(p);
          }
        }
        return true;
      },
      milliseconds(30000)))
      << "not every service printed its metrics port";

  const std::string dir = out + "/prometheus";
  fs::create_directories(dir);
  std::ofstream(dir + "/prometheus.yml") << RewrittenScrapeConfig(ports);
  const uint16_t port = FreeLoopbackPort();
  SpawnOptions spawn;
  spawn.stdout_file = dir + "/prometheus.log";
  ChildProcess prometheus({kPrometheus, "--config.file=" + dir + "/prometheus.yml", "--storage.tsdb.path=" + dir + "/data",
                           "--web.listen-address=127.0.0.1:" + std::to_string(port)},
                          spawn);
  ASSERT_TRUE(testing::WaitUntil([&] { return HttpGet("127.0.0.1", port, "/-/ready").find("Ready") != std::string::npos; },
                                 milliseconds(30000)))
      << "Prometheus did not become ready; see " << dir << "/prometheus.log";

  const PrometheusApi api(port);
  const std::set<std::string> every_job = {"replay", "quantifier", "learner", "actor"};
  // Up, and a bus counter, from every service; env steps from both actors; D and λ from the quantifier.
  bool all_there = testing::WaitUntil(
      [&] {
        return api.Labels("up == 1", "job") == every_job && api.Query("up{job=\"actor\"} == 1").size() == 2 &&
               api.Labels("pse_bus_messages_total", "job") == every_job &&
               api.Query("pse_env_steps_total > 0").size() == 2 &&
               !api.Query("pse_symmetry_degree{element=\"all\"}").empty() &&
               api.Labels("pse_lambda", "schedule") == std::set<std::string>{"augment", "loss"} &&
               !api.Query("rate(pse_env_steps_total[1m])").empty();
      },
      milliseconds(60000));
  EXPECT_TRUE(all_there);
  EXPECT_EQ(api.Labels("up == 1", "job"), every_job);
  EXPECT_EQ(api.Labels("pse_bus_messages_total", "job"), every_job) << "bus counters from every service";
  EXPECT_EQ(api.Labels("pse_env_steps_total > 0", "actor").size(), 2u) << "env steps from each actor";
  EXPECT_EQ(api.Labels("pse_symmetry_degree", "job"), std::set<std::string>{"quantifier"});
  EXPECT_EQ(api.Labels("pse_lambda", "schedule"), (std::set<std::string>{"augment", "loss"}));
  EXPECT_EQ(api.Labels("pse_learner_lambda", "job"), std::set<std::string>{"learner"}) << "λ in use, from the learner";
  const std::vector<Value> d = api.Query("pse_symmetry_degree{element=\"all\"}");
  ASSERT_EQ(d.size(), 1u);
  const double degree = std::stod(d[0].struct_value().fields().at("value").list_value().values(1).string_value());
  EXPECT_GT(degree, 0.0);
  EXPECT_LE(degree, 1.0);

  // Every dashboard query parses and runs; the core panels have data.
  for (const std::string& q : DashboardQueries()) {
    bool ok = false;
    std::string error;
    const std::vector<Value> result = api.Query(q, &ok, &error);
    EXPECT_TRUE(ok) << q << ": " << error;
    for (const char* must : {"pse_symmetry_degree", "pse_lambda{", "pse_env_steps_total", "pse_episode_return",
                             "pse_replay_size", "pse_learner_update_seconds", "pse_policy_lag", "pse_learner_iteration"}) {
      if (q.find(must) != std::string::npos) {
        EXPECT_FALSE(result.empty()) << "no data for dashboard query " << q;
      }
    }
  }

  prometheus.Stop(milliseconds(10000));
  up.Signal(SIGTERM);
  EXPECT_EQ(up.Wait(milliseconds(30000)).value_or(-1), 0);
}

}  // namespace
}  // namespace pse
