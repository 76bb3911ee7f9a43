// The deployment files as a cluster would read them: the compose file as
// docker-compose resolves it, every Kubernetes manifest, the Prometheus scrape
// config, the Grafana provisioning and dashboard, and both container Cyclone
// DDS configurations as Cyclone itself parses them.
#include <dds/dds.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "core/config/config.h"
#include "core/file_io.h"
#include "tests/util/test_util.h"

namespace pse {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) { return ReadWholeFile(path).value_or(""); }

// The config every deployment runs by default, and its metrics ports by role.
std::map<std::string, int> ConfiguredPorts() {
  const proto::ExperimentConfig c = config::LoadConfig(testing::SourcePath("configs/formation_change.pbtxt"));
  return {{"replay", static_cast<int>(c.services().replay_metrics_port())},
          {"learner", static_cast<int>(c.services().learner_metrics_port())},
          {"quantifier", static_cast<int>(c.services().quantifier_metrics_port())},
          {"actor", static_cast<int>(c.services().actor_metrics_port())}};
}

// The value after `flag` in a command or args list, "" if absent.
std::string FlagValue(const YAML::Node& list, const std::string& flag) {
  for (size_t i = 0; i + 1 < list.size(); ++i) {
    if (list[i].as<std::string>() == flag) return list[i + 1].as<std::string>();
  }
  return "";
}

// Cyclone must accept the XML as written; the interface and peers are pointed
// at loopback so that creating the domain sends nothing off this machine.
dds_return_t CycloneAccepts(std::string xml, dds_domainid_t domain) {
  xml = std::regex_replace(xml, std::regex(R"(<NetworkInterface autodetermine="true"/>)"), R"(<NetworkInterface name="lo"/>)");
  xml = std::regex_replace(xml, std::regex(R"(<Peer address="[^"]*"/>)"), R"(<Peer address="127.0.0.1"/>)");
  const dds_entity_t d = dds_create_domain(domain, xml.c_str());
  if (d > 0) dds_delete(d);
  return d;
}

std::vector<std::string> PeersIn(const std::string& xml) {
  std::vector<std::string> peers;
  const std::regex peer(R"re(<Peer address="([^"]*)"/>)re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), peer); it != std::sregex_iterator(); ++it) {
    peers.push_back((*it)[1]);
  }
  return peers;
}

// ---------------------------------------------------------------- compose

// A compose volume entry, in either syntax ("src:target[:mode]" or a map).
struct Mount {
  std::string source, target;
  bool named_volume = false;
};
Mount ParseMount(const YAML::Node& v) {
  Mount m;
  if (v.IsMap()) {
    m.source = v["source"].as<std::string>("");
    m.target = v["target"].as<std::string>();
    m.named_volume = v["type"].as<std::string>() == "volume";
  } else {
    std::istringstream parts(v.as<std::string>());
    std::getline(parts, m.source, ':');
    std::getline(parts, m.target, ':');
    m.named_volume = !m.source.empty() && m.source[0] != '/' && m.source[0] != '.';
  }
  return m;
}

class ComposeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const testing::CommandOutcome r =
        testing::RunCommand({"docker-compose", "--log-level", "ERROR", "-f", testing::SourcePath("deploy/docker-compose.yml"), "config"});
    ASSERT_EQ(r.exit_code, 0) << "docker-compose (Debian package docker-compose) rejects the file:\n" << r.output;
    resolved_ = new YAML::Node(YAML::Load(r.output));
  }
  static void TearDownTestSuite() { delete resolved_; }
  static YAML::Node Service(const std::string& name) { return (*resolved_)["services"][name]; }
  static YAML::Node* resolved_;
};
YAML::Node* ComposeTest::resolved_ = nullptr;

TEST_F(ComposeTest, HasEveryServiceAndActorsScale) {
  for (const char* s : {"replay", "quantifier", "learner", "actor", "prometheus", "grafana"}) {
    EXPECT_TRUE(Service(s).IsDefined()) << s;
  }
  const YAML::Node actor = Service("actor");
  EXPECT_FALSE(actor["container_name"].IsDefined()) << "a fixed container name stops --scale actor=N";
  EXPECT_FALSE(actor["ports"].IsDefined()) << "published host ports collide when actors scale";
  EXPECT_EQ(FlagValue(actor["command"], "--index"), "-1") << "replicas seed from their hostname";
}

TEST_F(ComposeTest, ServicesReadMountedConfigsAndTheComposeCycloneConfig) {
  for (const char* s : {"replay", "quantifier", "learner", "actor"}) {
    const YAML::Node svc = Service(s);
    const std::string config = FlagValue(svc["command"], "--config");
    ASSERT_EQ(config.rfind("/etc/pse/configs/", 0), 0u) << s << ": " << config;
    EXPECT_TRUE(fs::exists(testing::SourcePath("configs/" + config.substr(17)))) << config;
    EXPECT_EQ(FlagValue(svc["command"], "--metrics-bind"), "0.0.0.0") << s << ": Prometheus scrapes from another container";
    std::set<std::string> targets;
    for (const auto& v : svc["volumes"]) targets.insert(ParseMount(v).target);
    EXPECT_TRUE(targets.count("/etc/pse/configs")) << s;
    const std::string uri = svc["environment"]["CYCLONEDDS_URI"].as<std::string>();
    ASSERT_EQ(uri.rfind("file:///etc/pse/cyclonedds/", 0), 0u) << uri;
    EXPECT_TRUE(targets.count("/etc/pse/cyclonedds")) << s;
    EXPECT_TRUE(fs::exists(testing::SourcePath("deploy/cyclonedds/" + uri.substr(27)))) << uri;
  }
  const YAML::Node learner = Service("learner");
  const std::string dir = FlagValue(learner["command"], "--checkpoint-dir");
  bool on_volume = false;
  for (const auto& v : learner["volumes"]) {
    const Mount mount = ParseMount(v);
    on_volume |= mount.named_volume && dir.rfind(mount.target + "/", 0) == 0;
  }
  EXPECT_TRUE(on_volume) << "the learner's checkpoints (" << dir << ") must live on a named volume";
  EXPECT_EQ(dir, "/var/lib/pse/checkpoints/formation_change.pbtxt") << "a folder per config: runs never share checkpoints";
}

// DDS Security by default: the one-shot "security" service makes the material
// (once per config), every pse service waits for it, turns security on and sees
// its own role's folder only (never the CA's key); PSE_SECURITY_DIR= opts out.
TEST_F(ComposeTest, SecurityIsOnByDefaultAndEveryServiceSeesItsOwnRoleOnly) {
  const YAML::Node init = Service("security");
  ASSERT_TRUE(init.IsDefined());
  EXPECT_EQ(init["restart"].as<std::string>(""), "no") << "a one-shot init step";
  const std::string out = FlagValue(init["command"], "--out");
  EXPECT_EQ(out, "/var/lib/pse/security/formation_change.pbtxt") << "a folder per config: grants name the run";
  EXPECT_EQ(FlagValue(init["command"], "--config"), "/etc/pse/configs/formation_change.pbtxt");
  bool if_absent = false;
  for (const auto& word : init["command"]) if_absent |= word.as<std::string>() == "--if-absent";
  EXPECT_TRUE(if_absent) << "made once, then left as it is";
  const std::map<std::string, std::string> roles = {
      {"replay", "replay"}, {"quantifier", "quantifier"}, {"learner", "learner"}, {"learner-1", "learner"}, {"actor", "actor"}};
  for (const auto& [service, role] : roles) {
    const YAML::Node svc = Service(service);
    if (!svc.IsDefined()) continue;  // learner-1 is behind a profile.
    const std::string dir = svc["environment"]["PSE_SECURITY_DIR"].as<std::string>("");
    ASSERT_EQ(dir, "/etc/pse/security") << service;
    std::set<std::string> seen;
    for (const auto& v : svc["volumes"]) {
      const Mount mount = ParseMount(v);
      if (mount.source.find("/security") == std::string::npos) continue;
      EXPECT_EQ(mount.target.rfind(dir + "/", 0), 0u) << service << " " << mount.target;
      seen.insert(mount.target.substr(dir.size() + 1));
      EXPECT_EQ(fs::path(mount.source).filename(), role) << service << " " << mount.source;
      EXPECT_NE(mount.source.find("/deploy/security/formation_change.pbtxt/"), std::string::npos) << mount.source;
    }
    EXPECT_EQ(seen, (std::set<std::string>{role})) << service << ": its own role's folder, nothing else";
    if (service != "learner-1") {
      EXPECT_EQ(svc["depends_on"]["security"]["condition"].as<std::string>(""), "service_completed_successfully")
          << service << " starts after the material exists";
    }
  }
  // The opt-out: an empty PSE_SECURITY_DIR (services then join the plain bus).
  const testing::CommandOutcome plain = testing::RunCommand(
      {"env", "PSE_SECURITY_DIR=", "docker-compose", "--log-level", "ERROR", "-f",
       testing::SourcePath("deploy/docker-compose.yml"), "config"});
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(YAML::Load(plain.output)["services"]["actor"]["environment"]["PSE_SECURITY_DIR"].as<std::string>("x"), "");
}

TEST_F(ComposeTest, PrometheusScrapesEveryServiceOnItsPortAndPortsAgreeWithTheConfig) {
  const YAML::Node prometheus = YAML::LoadFile(testing::SourcePath("deploy/prometheus/prometheus.yml"));
  const std::map<std::string, int> configured = ConfiguredPorts();
  std::set<std::string> jobs;
  for (const auto& job : prometheus["scrape_configs"]) {
    const std::string name = job["job_name"].as<std::string>();
    jobs.insert(name);
    ASSERT_TRUE(Service(name).IsDefined()) << "job " << name << " names no compose service";
    const int port = std::stoi(FlagValue(Service(name)["command"], "--metrics-port"));
    int scraped = 0;
    if (job["static_configs"]) {
      const std::string target = job["static_configs"][0]["targets"][0].as<std::string>();
      EXPECT_EQ(target.substr(0, target.find(':')), name);
      scraped = std::stoi(target.substr(target.find(':') + 1));
    } else {
      EXPECT_EQ(job["dns_sd_configs"][0]["names"][0].as<std::string>(), name) << "replicas found by DNS";
      scraped = job["dns_sd_configs"][0]["port"].as<int>();
    }
    EXPECT_EQ(scraped, port) << name;
    EXPECT_EQ(port, configured.at(name)) << name << ": compose and configs/formation_change.pbtxt disagree";
  }
  EXPECT_EQ(jobs, (std::set<std::string>{"replay", "quantifier", "learner", "actor"}));
}

// The scrape config for `make run` on one machine: the same jobs, on the
// ports pse up gives the default config's services (actor i: base + i).
TEST(LocalScrapeConfigTest, TargetsTheDefaultConfigsPortsOnLoopback) {
  const YAML::Node local = YAML::LoadFile(testing::SourcePath("deploy/prometheus/local.yml"));
  const std::map<std::string, int> configured = ConfiguredPorts();
  const proto::ExperimentConfig c = config::LoadConfig(testing::SourcePath("configs/formation_change.pbtxt"));
  std::set<std::string> jobs;
  for (const auto& job : local["scrape_configs"]) {
    const std::string name = job["job_name"].as<std::string>();
    jobs.insert(name);
    const YAML::Node targets = job["static_configs"][0]["targets"];
    const size_t expected = name == "actor" ? c.services().actors() : 1;
    ASSERT_EQ(targets.size(), expected) << name;
    for (size_t i = 0; i < targets.size(); ++i) {
      EXPECT_EQ(targets[i].as<std::string>(), "127.0.0.1:" + std::to_string(configured.at(name) + static_cast<int>(i)));
    }
  }
  EXPECT_EQ(jobs, (std::set<std::string>{"replay", "quantifier", "learner", "actor"}));
}

// ---------------------------------------------------------------- Dockerfile

// The Debian package that owns a shared library file, "" if none does.
std::string OwningPackage(const std::string& path) {
  std::vector<std::string> candidates = {path, fs::canonical(path).string()};
  for (const std::string& c : std::vector<std::string>(candidates)) {
    if (c.rfind("/usr/lib/", 0) == 0) candidates.push_back(c.substr(4));  // Merged /usr: dpkg may know /lib/….
  }
  for (const std::string& c : candidates) {
    const testing::CommandOutcome r = testing::RunCommand({"dpkg-query", "-S", c});
    if (r.exit_code == 0) return r.output.substr(0, r.output.find_first_of(":,"));
  }
  return "";
}

// No Docker engine here, so the runtime stage is checked against what the
// built binaries really link: every library they need directly must come
// from a package that stage installs (or from the base image).
TEST(DockerfileTest, RuntimeStageInstallsThePackageOfEveryLibraryTheBinariesLink) {
  const std::string dockerfile = ReadFile(testing::SourcePath("deploy/Dockerfile"));
  const size_t runtime = dockerfile.find(" AS runtime");
  ASSERT_NE(runtime, std::string::npos);
  const std::string stage = dockerfile.substr(runtime, dockerfile.find("\nFROM ", runtime) - runtime);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(stage, m, std::regex(R"(--no-install-recommends([^&]*)&&)")));
  std::set<std::string> installed = {"libc6", "libgcc-s1", "libstdc++6"};  // In debian:bookworm-slim already.
  std::istringstream words(std::regex_replace(m[1].str(), std::regex(R"(\\)"), " "));
  for (std::string w; words >> w;) installed.insert(w);
  EXPECT_NE(dockerfile.find("make deps-build"), std::string::npos) << "the build stage installs the Makefile's packages";
  for (const char* binary : {"pse", "pse-torch", "pse-replay", "pse-quantifier", "pse-learner", "pse-actor", "pse-robot"}) {
    const std::string path = testing::BinaryPath(binary);
    EXPECT_NE(dockerfile.find("/src/build/bin/" + std::string(binary) + " "), std::string::npos) << binary << " is not copied";
    const testing::CommandOutcome needed = testing::RunCommand({"readelf", "-d", path});
    const testing::CommandOutcome resolved = testing::RunCommand({"ldd", path});
    ASSERT_EQ(needed.exit_code, 0) << needed.output;
    const std::regex needed_line(R"(\(NEEDED\)\s+Shared library: \[([^\]]+)\])");
    for (auto it = std::sregex_iterator(needed.output.begin(), needed.output.end(), needed_line); it != std::sregex_iterator(); ++it) {
      const std::string lib = (*it)[1];
      std::smatch where;
      ASSERT_TRUE(std::regex_search(resolved.output, where, std::regex(std::regex_replace(lib, std::regex(R"([.+])"), R"(\$&)") + R"( => (\S+))")))
          << binary << ": ldd does not resolve " << lib;
      static std::map<std::string, std::string> owner;  // The binaries share most libraries.
      if (!owner.count(lib)) owner[lib] = OwningPackage(where[1]);
      const std::string package = owner[lib];
      ASSERT_FALSE(package.empty()) << lib << " at " << where[1] << " belongs to no package";
      EXPECT_TRUE(installed.count(package)) << binary << " links " << lib << " from " << package
                                            << ", which the runtime stage of deploy/Dockerfile does not install";
    }
  }
}

// ---------------------------------------------------------------- Grafana

TEST(GrafanaTest, DashboardParsesAndChartsSymmetryLambdaAndTheDataPath) {
  google::protobuf::Struct dashboard;
  const auto status =
      google::protobuf::util::JsonStringToMessage(ReadFile(testing::SourcePath("deploy/grafana/dashboards/pse.json")), &dashboard);
  ASSERT_TRUE(status.ok()) << status.ToString();
  const YAML::Node datasources =
      YAML::LoadFile(testing::SourcePath("deploy/grafana/provisioning/datasources/prometheus.yml"));
  const std::string uid = datasources["datasources"][0]["uid"].as<std::string>();
  EXPECT_EQ(datasources["datasources"][0]["url"].as<std::string>(), "http://prometheus:9090");
  std::string queries;
  std::set<double> ids;
  int charts = 0;
  for (const auto& p : dashboard.fields().at("panels").list_value().values()) {
    const auto& panel = p.struct_value().fields();
    EXPECT_TRUE(ids.insert(panel.at("id").number_value()).second) << "duplicate panel id";
    if (panel.at("type").string_value() == "row") continue;
    ++charts;
    EXPECT_EQ(panel.at("datasource").struct_value().fields().at("uid").string_value(), uid)
        << panel.at("title").string_value() << ": not the provisioned data source";
    ASSERT_GT(panel.at("targets").list_value().values_size(), 0) << panel.at("title").string_value();
    for (const auto& t : panel.at("targets").list_value().values()) {
      const std::string expr = t.struct_value().fields().at("expr").string_value();
      EXPECT_FALSE(expr.empty()) << panel.at("title").string_value();
      queries += expr + "\n";
    }
  }
  EXPECT_GE(charts, 10);
  for (const char* metric : {"pse_symmetry_degree", "pse_symmetry_degree_std", "pse_lambda", "pse_learner_iteration",
                             "pse_symmetry_regime", "pse_episode_return", "pse_env_steps_total", "pse_replay_size",
                             "pse_replay_dropped_total", "pse_learner_update_seconds", "pse_policy_lag", "pse_policy_version",
                             "pse_bus_dropped_total", "pse_learner_trained_steps_total", "pse_replay_steps_total",
                             "pse_actor_wait_seconds_total", "pse_eval", "pse_eval_version"}) {
    EXPECT_NE(queries.find(metric), std::string::npos) << "no panel queries " << metric;
  }
}

// ---------------------------------------------------------------- Cyclone

TEST(CycloneConfigTest, ContainerConfigsParseAndAMisspeltOneDoesNot) {
  const std::string compose = ReadFile(testing::SourcePath("deploy/cyclonedds/compose.xml"));
  EXPECT_GT(CycloneAccepts(compose, 201), 0);
  EXPECT_EQ(PeersIn(compose), (std::vector<std::string>{"replay", "quantifier", "learner"}));
  const std::string broken = std::regex_replace(compose, std::regex("AllowMulticast"), "AllowMultycast");
  EXPECT_LT(CycloneAccepts(broken, 202), 0) << "the check must be able to fail";
}

// ---------------------------------------------------------------- Kubernetes

struct Manifests {
  std::vector<YAML::Node> objects;
  std::vector<YAML::Node> Kind(const std::string& kind) const {
    std::vector<YAML::Node> out;
    for (const auto& o : objects)
      if (o["kind"].as<std::string>() == kind) out.push_back(o);
    return out;
  }
  bool Has(const std::string& kind, const std::string& name) const { return Index(kind, name) >= 0; }
  // The object; a test asserts Has() first.
  YAML::Node Find(const std::string& kind, const std::string& name) const { return objects.at(static_cast<size_t>(Index(kind, name))); }
  int Index(const std::string& kind, const std::string& name) const {
    for (size_t i = 0; i < objects.size(); ++i) {
      if (objects[i]["kind"].as<std::string>() == kind && objects[i]["metadata"]["name"].as<std::string>() == name) {
        return static_cast<int>(i);
      }
    }
    return -1;
  }
  std::vector<YAML::Node> Workloads() const {
    auto w = Kind("Deployment");
    for (const auto& s : Kind("StatefulSet")) w.push_back(s);
    return w;
  }
};

Manifests LoadManifests() {
  Manifests m;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::SourcePath("k8s")))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    for (const auto& doc : YAML::LoadAllFromFile(f.string())) {
      if (!doc.IsNull()) m.objects.push_back(doc);
    }
  }
  return m;
}

bool LabelsMatch(const YAML::Node& selector, const YAML::Node& labels) {
  if (!selector || selector.size() == 0) return false;
  for (const auto& kv : selector) {
    const std::string key = kv.first.as<std::string>();
    if (!labels[key] || labels[key].as<std::string>() != kv.second.as<std::string>()) return false;
  }
  return true;
}

std::string Role(const YAML::Node& workload) {
  return workload["spec"]["template"]["metadata"]["labels"]["app.kubernetes.io/component"].as<std::string>();
}

TEST(KubernetesTest, EveryManifestParsesAndEveryObjectIsNamespacedInPse) {
  const Manifests m = LoadManifests();
  ASSERT_GE(m.objects.size(), 10u);
  for (const auto& o : m.objects) {
    ASSERT_TRUE(o["apiVersion"] && o["kind"] && o["metadata"]["name"]) << YAML::Dump(o);
    if (o["kind"].as<std::string>() != "Namespace") {
      EXPECT_EQ(o["metadata"]["namespace"].as<std::string>(), "pse");
    }
  }
  EXPECT_TRUE(m.Has("Namespace", "pse"));
  std::set<std::string> roles;
  for (const auto& w : m.Workloads()) roles.insert(Role(w));
  EXPECT_EQ(roles, (std::set<std::string>{"replay", "quantifier", "learner", "actor"}));
  EXPECT_TRUE(m.Has("Deployment", "pse-actor")) << "actors scale with kubectl scale deployment";
  EXPECT_TRUE(m.Has("StatefulSet", "pse-learner"));
}

TEST(KubernetesTest, SelectorsMatchLabelsAndServicesSelectAWorkload) {
  const Manifests m = LoadManifests();
  for (const auto& w : m.Workloads()) {
    EXPECT_TRUE(LabelsMatch(w["spec"]["selector"]["matchLabels"], w["spec"]["template"]["metadata"]["labels"]))
        << w["metadata"]["name"];
  }
  for (const auto& s : m.Kind("Service")) {
    int selected = 0;
    for (const auto& w : m.Workloads()) selected += LabelsMatch(s["spec"]["selector"], w["spec"]["template"]["metadata"]["labels"]);
    EXPECT_EQ(selected, 1) << "service " << s["metadata"]["name"] << " selects " << selected << " workloads";
    EXPECT_EQ(s["spec"]["clusterIP"].as<std::string>(), "None") << "DDS peers need the pod address: headless";
  }
  ASSERT_TRUE(m.Has("StatefulSet", "pse-learner"));
  const YAML::Node learner = m.Find("StatefulSet", "pse-learner");
  const std::string service_name = learner["spec"]["serviceName"].as<std::string>();
  ASSERT_TRUE(m.Has("Service", service_name)) << "the StatefulSet's serviceName must exist";
  const YAML::Node governing = m.Find("Service", service_name);
  EXPECT_TRUE(LabelsMatch(governing["spec"]["selector"], learner["spec"]["template"]["metadata"]["labels"]));
}

TEST(KubernetesTest, EveryReferencedConfigMapServiceAndClaimExists) {
  const Manifests m = LoadManifests();
  for (const auto& w : m.Workloads()) {
    const YAML::Node pod = w["spec"]["template"]["spec"];
    std::set<std::string> volumes;
    for (const auto& v : pod["volumes"]) {
      volumes.insert(v["name"].as<std::string>());
      if (v["configMap"]) {
        EXPECT_TRUE(m.Has("ConfigMap", v["configMap"]["name"].as<std::string>())) << v["name"];
      }
      if (v["persistentVolumeClaim"]) {
        EXPECT_TRUE(m.Has("PersistentVolumeClaim", v["persistentVolumeClaim"]["claimName"].as<std::string>()));
      }
    }
    for (const auto& t : w["spec"]["volumeClaimTemplates"]) volumes.insert(t["metadata"]["name"].as<std::string>());
    for (const auto& c : pod["containers"]) {
      for (const auto& mount : c["volumeMounts"]) {
        EXPECT_TRUE(volumes.count(mount["name"].as<std::string>())) << Role(w) << " mounts unknown " << mount["name"];
      }
      // The Cyclone config the container is told to use is the mounted ConfigMap's key.
      std::string uri, peers;
      for (const auto& e : c["env"]) {
        if (e["name"].as<std::string>() == "CYCLONEDDS_URI") uri = e["value"].as<std::string>();
        if (e["name"].as<std::string>() == "PSE_DDS_PEERS") peers = e["value"].as<std::string>();
      }
      EXPECT_EQ(uri, "file:///etc/pse/cyclonedds/cyclonedds.xml") << Role(w);
      std::istringstream names(peers);
      for (std::string peer; names >> peer;) EXPECT_TRUE(m.Has("Service", peer)) << "peer " << peer << " is no Service";
    }
  }
  ASSERT_TRUE(m.Has("StatefulSet", "pse-learner"));
  const YAML::Node learner = m.Find("StatefulSet", "pse-learner");
  ASSERT_EQ(learner["spec"]["volumeClaimTemplates"].size(), 1u) << "checkpoints on a PersistentVolumeClaim";
  const std::string dir = FlagValue(learner["spec"]["template"]["spec"]["containers"][0]["args"], "--checkpoint-dir");
  bool mounted = false;
  for (const auto& mount : learner["spec"]["template"]["spec"]["containers"][0]["volumeMounts"]) {
    mounted |= mount["name"].as<std::string>() == "checkpoints" && mount["mountPath"].as<std::string>() == dir;
  }
  EXPECT_TRUE(mounted) << "--checkpoint-dir " << dir << " is not the claim's mount";
}

TEST(KubernetesTest, ContainersHaveResourcesProbesAndPortsThatAgreeWithTheConfig) {
  const Manifests m = LoadManifests();
  const std::map<std::string, int> configured = ConfiguredPorts();
  for (const auto& w : m.Workloads()) {
    const std::string role = Role(w);
    const YAML::Node annotations = w["spec"]["template"]["metadata"]["annotations"];
    EXPECT_EQ(annotations["prometheus.io/scrape"].as<std::string>(), "true") << role;
    for (const auto& c : w["spec"]["template"]["spec"]["containers"]) {
      for (const char* kind : {"requests", "limits"}) {
        for (const char* what : {"cpu", "memory"}) EXPECT_TRUE(c["resources"][kind][what]) << role << " " << kind << "." << what;
      }
      std::map<std::string, int> ports;
      for (const auto& p : c["ports"]) ports[p["name"].as<std::string>()] = p["containerPort"].as<int>();
      ASSERT_TRUE(ports.count("metrics")) << role;
      const int port = ports.at("metrics");
      EXPECT_EQ(port, configured.at(role)) << role << ": manifest and configs/formation_change.pbtxt disagree";
      EXPECT_EQ(std::stoi(FlagValue(c["args"], "--metrics-port")), port) << role;
      EXPECT_EQ(FlagValue(c["args"], "--metrics-bind"), "0.0.0.0") << role;
      EXPECT_EQ(std::stoi(annotations["prometheus.io/port"].as<std::string>()), port) << role;
      for (const char* probe : {"livenessProbe", "readinessProbe"}) {
        ASSERT_TRUE(c[probe]["httpGet"]) << role << " has no " << probe;
        const std::string p = c[probe]["httpGet"]["port"].as<std::string>();
        EXPECT_TRUE(p == "metrics" || std::stoi(p) == port) << role << " " << probe << " probes port " << p;
      }
    }
  }
  for (const auto& s : m.Kind("Service")) {
    const std::string role = s["spec"]["selector"]["app.kubernetes.io/component"].as<std::string>();
    EXPECT_EQ(s["spec"]["ports"][0]["port"].as<int>(), configured.at(role)) << s["metadata"]["name"];
  }
}

// DDS Security by default: every workload turns it on and mounts its own role's
// Secret only (the folder `pse security init` writes per role), never the CA's;
// the Job that makes them may touch Secrets only, and leaves existing material.
TEST(KubernetesTest, SecurityIsOnByDefaultAndEachWorkloadMountsOnlyItsRolesSecret) {
  const Manifests m = LoadManifests();
  for (const auto& w : m.Workloads()) {
    const std::string role = Role(w);
    const YAML::Node pod = w["spec"]["template"]["spec"];
    const YAML::Node container = pod["containers"][0];
    EXPECT_EQ(container["env"][0]["name"].as<std::string>(), "PSE_SECURITY_DIR") << role;
    EXPECT_EQ(container["env"][0]["value"].as<std::string>(), "/etc/pse/security") << role;
    std::vector<std::string> secrets;
    for (const auto& v : pod["volumes"]) {
      if (v["secret"]) secrets.push_back(v["secret"]["secretName"].as<std::string>());
    }
    EXPECT_EQ(secrets, (std::vector<std::string>{"pse-security-" + role})) << role << ": its own role's Secret only";
    EXPECT_EQ(pod["volumes"][0]["name"].as<std::string>(), "security") << role;
    EXPECT_EQ(pod["volumes"][0]["secret"]["defaultMode"].as<int>(), 0400) << role;
    EXPECT_FALSE(pod["volumes"][0]["secret"]["items"]) << role << ": every key, crl.pem too once it exists";
    const YAML::Node mount = container["volumeMounts"][0];
    EXPECT_EQ(mount["name"].as<std::string>(), "security") << role;
    EXPECT_EQ(mount["mountPath"].as<std::string>(), "/etc/pse/security/" + role) << role;
    EXPECT_TRUE(mount["readOnly"].as<bool>()) << role;
  }
  ASSERT_TRUE(m.Has("Job", "pse-security-init"));
  const YAML::Node job = m.Find("Job", "pse-security-init")["spec"]["template"]["spec"];
  const std::string account = job["serviceAccountName"].as<std::string>();
  EXPECT_TRUE(m.Has("ServiceAccount", account));
  bool bound = false;
  for (const auto& binding : m.Kind("RoleBinding")) {
    if (binding["subjects"][0]["name"].as<std::string>() != account) continue;
    bound = true;
    ASSERT_TRUE(m.Has("Role", binding["roleRef"]["name"].as<std::string>()));
    const YAML::Node rules = m.Find("Role", binding["roleRef"]["name"].as<std::string>())["rules"];
    ASSERT_EQ(rules.size(), 1u);
    EXPECT_EQ(rules[0]["resources"].size(), 1u);
    EXPECT_EQ(rules[0]["resources"][0].as<std::string>(), "secrets") << "the Job may touch Secrets only";
  }
  EXPECT_TRUE(bound) << "the Job's service account has no RoleBinding";
  const std::string script = job["containers"][0]["args"][0].as<std::string>();
  EXPECT_NE(script.find("pse security init --out /work/material --config /etc/pse/run/run.pbtxt"), std::string::npos)
      << "the grants name the run of the mounted config";
  EXPECT_NE(script.find("get secret pse-security-ca"), std::string::npos) << "made once: existing material is left";
  std::smatch roles;
  ASSERT_TRUE(std::regex_search(script, roles, std::regex("for role in ([a-z ]+); do"))) << script;
  for (const auto& w : m.Workloads()) {
    EXPECT_NE(std::string(roles[1]).find(Role(w)), std::string::npos) << Role(w) << " has no Secret made";
  }
  EXPECT_NE(std::string(roles[1]).find("robot"), std::string::npos) << "robots fetch pse-security-robot";
  EXPECT_LT(script.find("pse-security-$role"), script.find("pse-security-ca \\"))
      << "the CA's Secret, the mark of complete material, comes last";
}

// A JSON-patch pointer into a YAML node ("/a/0/b"): the node, or a null one.
YAML::Node AtPointer(YAML::Node node, const std::string& pointer, std::string* last = nullptr) {
  std::vector<std::string> parts;
  std::istringstream in(pointer.substr(1));
  for (std::string part; std::getline(in, part, '/');) parts.push_back(part);
  if (last != nullptr) {
    *last = parts.back();
    parts.pop_back();
  }
  for (const std::string& part : parts) {
    node.reset(node.IsSequence() ? node[std::stoi(part)] : node[part]);
    if (!node) return YAML::Node();
  }
  return node;
}

// The opt-out overlay: every manifest but the Job's, and per workload patches
// whose tests pass and whose removals leave no security in it (applied here).
TEST(KubernetesTest, ThePlainOverlayRemovesExactlyTheSecurityOfEveryWorkload) {
  const YAML::Node kustomization = YAML::LoadFile(testing::SourcePath("k8s/plain/kustomization.yaml"));
  std::set<std::string> resources;
  for (const auto& r : kustomization["resources"]) resources.insert(r.as<std::string>());
  for (const auto& e : fs::directory_iterator(testing::SourcePath("k8s"))) {
    if (e.path().extension() != ".yaml") continue;
    const std::string name = e.path().filename().string();
    EXPECT_EQ(resources.count("../" + name), name == "05-security.yaml" ? 0u : 1u) << name;
  }
  const Manifests m = LoadManifests();
  std::set<std::string> patched;
  for (const auto& p : kustomization["patches"]) {
    const std::string kind = p["target"]["kind"].as<std::string>(), name = p["target"]["name"].as<std::string>();
    ASSERT_TRUE(m.Has(kind, name)) << kind << " " << name;
    YAML::Node workload = YAML::Clone(m.Find(kind, name));
    for (const auto& op : YAML::Load(p["patch"].as<std::string>())) {
      const std::string path = op["path"].as<std::string>();
      if (op["op"].as<std::string>() == "test") {
        const YAML::Node at = AtPointer(workload, path);
        ASSERT_TRUE(at) << name << ": " << path;
        EXPECT_EQ(at.as<std::string>(), op["value"].as<std::string>()) << name << ": " << path;
      } else {
        ASSERT_EQ(op["op"].as<std::string>(), "remove");
        std::string index;
        YAML::Node parent = AtPointer(workload, path, &index);
        ASSERT_TRUE(parent && parent.IsSequence()) << name << ": " << path;
        YAML::Node kept(YAML::NodeType::Sequence);
        for (size_t i = 0; i < parent.size(); ++i) {
          if (static_cast<int>(i) != std::stoi(index)) kept.push_back(parent[i]);
        }
        parent = kept;
      }
    }
    EXPECT_EQ(YAML::Dump(workload).find("security"), std::string::npos) << name << " keeps security after the patch";
    patched.insert(name);
  }
  for (const auto& w : m.Workloads()) EXPECT_TRUE(patched.count(w["metadata"]["name"].as<std::string>())) << Role(w);
}

TEST(KubernetesTest, LearnerRanksAreTheStatefulSetsReplicasAndMeetAtRankZerosStableName) {
  const Manifests m = LoadManifests();
  const proto::ExperimentConfig c = config::LoadConfig(testing::SourcePath("configs/formation_change.pbtxt"));
  const YAML::Node learner = m.Find("StatefulSet", "pse-learner");
  EXPECT_EQ(learner["spec"]["replicas"].as<uint32_t>(), c.services().learners()) << "replicas = services.learners";
  EXPECT_EQ(learner["spec"]["podManagementPolicy"].as<std::string>(), "Parallel") << "ranks must start together";
  const YAML::Node container = learner["spec"]["template"]["spec"]["containers"][0];
  const std::string service = learner["spec"]["serviceName"].as<std::string>();
  EXPECT_EQ(FlagValue(container["args"], "--rendezvous-host"), "pse-learner-0." + service);
  int container_port = 0, service_port = 0;
  for (const auto& p : container["ports"]) {
    if (p["name"].as<std::string>() == "rendezvous") container_port = p["containerPort"].as<int>();
  }
  for (const auto& p : m.Find("Service", service)["spec"]["ports"]) {
    if (p["name"].as<std::string>() == "rendezvous") service_port = p["port"].as<int>();
  }
  EXPECT_EQ(container_port, static_cast<int>(c.services().learner_rendezvous_port()));
  EXPECT_EQ(service_port, container_port);
}

TEST(KubernetesTest, RunConfigIsTheRepositoryConfigAndCycloneListsTheHeadlessServices) {
  const Manifests m = LoadManifests();
  ASSERT_TRUE(m.Has("ConfigMap", "pse-config"));
  const YAML::Node config = m.Find("ConfigMap", "pse-config");
  EXPECT_EQ(config["data"]["run.pbtxt"].as<std::string>(), ReadFile(testing::SourcePath("configs/formation_change.pbtxt")))
      << "k8s/10-config.yaml drifted from configs/formation_change.pbtxt";
  ASSERT_TRUE(m.Has("ConfigMap", "pse-cyclonedds"));
  const YAML::Node cyclone = m.Find("ConfigMap", "pse-cyclonedds");
  const std::string xml = cyclone["data"]["cyclonedds.xml"].as<std::string>();
  EXPECT_GT(CycloneAccepts(xml, 203), 0);
  std::set<std::string> headless;
  for (const auto& s : m.Kind("Service")) headless.insert(s["metadata"]["name"].as<std::string>());
  const std::vector<std::string> peers = PeersIn(xml);
  EXPECT_EQ(std::set<std::string>(peers.begin(), peers.end()), headless);
}

}  // namespace
}  // namespace pse
