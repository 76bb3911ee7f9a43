// The other process of the two-process bus tests. Modes:
//   echo TYPE N        take N messages of TYPE from "<topic>_ping", publish each on "<topic>_pong"
//   weights V BYTES    publish weights versions 1..V of BYTES each, print "published", then wait
//   stream N           publish N trajectory chunks back to back (chunk_seq 0..N-1)
//   garbage            valid / corrupt / mistyped / foreign samples interleaved on trajectories
//   inject TOPIC N     N rounds of corrupt, mistyped and foreign samples on TOPIC, one round per 100 ms
//   bad-episodes N     N rounds of well-formed but bad off-policy input: a navigation episode with NaN,
//                      one of another task, one cut short, and a SampleRequest for 10⁶ episodes
//   forge-weights V N  take the learner's newest snapshot off the weights topic, set its version to V and
//                      publish that copy N times, one per 100 ms (the forged-version attack of issue 14)
//   forge-epoch V N    the same copy under a new learner epoch that "began" an hour from now, version V,
//                      N times (issue 31's forgery: it had captured actors until the learner restarted)
//   publish-weights V N  publish a made-up snapshot of version V N times, one per 100 ms
//   count-weights S    take weights for S seconds, print "received N newest V"
// Every mode takes --run RUN --domain D and gives up after 60 s. With
// --security-dir DIR --role R the peer joins with DDS Security as role R
// (--unchecked: without pse's own checks, as an outsider's stack would).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <string>
#include <thread>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "core/flags.h"
#include "core/memory.h"
#include "rollout/episodes.h"
#include "tests/util/messages.h"

namespace pse {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kGiveUp(60000);

void Ready(const char* what) {
  std::printf("%s\n", what);
  std::fflush(stdout);
}

template <typename Msg>
int Echo(bus::Participant& participant, const bus::Topic<Msg>& topic, int count) {
  const std::string ping = std::string(topic.name) + "_ping";
  const std::string pong = std::string(topic.name) + "_pong";
  bus::Subscriber<Msg> in(participant, bus::Topic<Msg>{ping, topic.profile});
  bus::Publisher<Msg> out(participant, bus::Topic<Msg>{pong, topic.profile});
  Ready("ready");
  const auto deadline = std::chrono::steady_clock::now() + kGiveUp;
  int echoed = 0;
  while (echoed < count && std::chrono::steady_clock::now() < deadline) {
    for (const Msg& m : in.Take(milliseconds(50))) {
      if (!out.WaitForSubscribers(1, kGiveUp) || !out.Publish(m)) return 3;
      ++echoed;
    }
  }
  // Keep the writer alive until the reader had time to take the last sample.
  std::this_thread::sleep_for(milliseconds(500));
  return echoed == count ? 0 : 4;
}

int RunEcho(bus::Participant& p, const std::string& type, int count) {
  if (type == "TrajectoryChunk") return Echo(p, bus::topics::kTrajectories, count);
  if (type == "SampleRequest") return Echo(p, bus::topics::kSampleRequests, count);
  if (type == "SampleBatch") return Echo(p, bus::topics::kSampleBatches, count);
  if (type == "WeightsSnapshot") return Echo(p, bus::topics::kWeights, count);
  if (type == "SymmetryEstimate") return Echo(p, bus::topics::kSymmetry, count);
  std::fprintf(stderr, "bus_peer: unknown type %s\n", type.c_str());
  return 2;
}

int RunWeights(bus::Participant& p, int versions, size_t bytes) {
  bus::Publisher<proto::WeightsSnapshot> pub(p, bus::topics::kWeights);
  for (int v = 1; v <= versions; ++v) {
    if (!pub.Publish(testing::ExampleWeights(static_cast<uint64_t>(v), bytes))) return 3;
  }
  Ready("published");
  std::this_thread::sleep_for(kGiveUp);  // The test stops us by pid.
  return 0;
}

int RunStream(bus::Participant& p, int count) {
  bus::Publisher<proto::TrajectoryChunk> pub(p, bus::topics::kTrajectories);
  Ready("ready");
  if (!pub.WaitForSubscribers(1, kGiveUp)) return 3;
  for (int i = 0; i < count; ++i) {
    if (!pub.Publish(testing::ExampleChunk(static_cast<uint64_t>(i)))) return 4;
  }
  Ready("done");
  std::this_thread::sleep_for(milliseconds(2000));
  return 0;
}

int RunGarbage(bus::Participant& p) {
  bus::RawPublisher raw(p, bus::topics::kTrajectories.name, bus::topics::kTrajectories.profile);
  Ready("ready");
  if (!raw.WaitForSubscribers(1, kGiveUp)) return 3;
  const std::string& run = p.options().run_id;
  const std::string type = proto::TrajectoryChunk::descriptor()->full_name();
  const std::string garbage(1000, '\xee');
  int seq = 0;
  auto valid = [&] { return testing::ExampleChunk(static_cast<uint64_t>(seq++)).SerializeAsString(); };
  auto write = [&](const std::string& r, const std::string& t, const std::string& bytes) {
    return raw.Write({r, t, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()});
  };
  bool ok = write(run, type, valid()) && write(run, type, garbage) && write(run, type, valid()) &&
            write(run, "pse.proto.SymmetryEstimate", valid()) && write(run, type, valid()) &&
            write("another-run", type, valid()) && write(run, "", garbage) && write(run, type, valid());
  Ready("done");
  std::this_thread::sleep_for(milliseconds(2000));
  return ok ? 0 : 4;
}

int RunInject(bus::Participant& p, const std::string& topic, int rounds) {
  bus::RawPublisher raw(p, topic, topic == "pse_weights" || topic == "pse_symmetry" ? bus::QosProfile::kLatest
                                                                                     : bus::QosProfile::kStream);
  Ready("ready");
  if (!raw.WaitForSubscribers(1, kGiveUp)) return 3;
  const std::string garbage(300, '\x9c');
  const std::string& run = p.options().run_id;
  for (int r = 0; r < rounds; ++r) {
    const auto* bytes = reinterpret_cast<const uint8_t*>(garbage.data());
    // The right type name with a payload that is no such message, a foreign type, a foreign run.
    const char* types[] = {"pse.proto.TrajectoryChunk", "pse.proto.SampleRequest", "pse.proto.SampleBatch",
                           "pse.proto.WeightsSnapshot", "pse.proto.SymmetryEstimate"};
    for (const char* type : types) {
      if (!raw.Write({run, type, bytes, garbage.size()})) return 4;
    }
    if (!raw.Write({run, "not.a.Type", bytes, garbage.size()}) || !raw.Write({"someone-else", types[0], bytes, garbage.size()})) {
      return 4;
    }
    std::this_thread::sleep_for(milliseconds(100));
  }
  Ready("done");
  return 0;
}

int RunBadEpisodes(bus::Participant& p, int rounds) {
  bus::Publisher<proto::TrajectoryChunk> chunks(p, bus::topics::kTrajectories);
  bus::Publisher<proto::SampleRequest> requests(p, bus::topics::kSampleRequests);
  Ready("ready");
  if (!chunks.WaitForSubscribers(1, kGiveUp) || !requests.WaitForSubscribers(1, kGiveUp)) return 3;
  rollout::EpisodeCollector collector(proto::NAVIGATION, sim::EnvOptions{}, 1, 5);
  std::mt19937_64 rng(5);
  rollout::EpisodeStats stats;
  proto::TrajectoryChunk good = collector.Collect(nullptr, rollout::Exploration::Uniform(), rng, &stats).front();
  good.set_run_id(p.options().run_id);
  good.set_actor_id("bad-peer");
  proto::TrajectoryChunk nan = good, foreign_task = good, cut = good;
  nan.set_next_observations(3, std::nanf(""));
  foreign_task.set_task(proto::PREDATOR_PREY);
  cut.clear_next_observations();
  proto::SampleRequest greedy;
  greedy.set_learner_id("bad-peer");
  greedy.set_request_id(1);
  greedy.set_episodes(1000000);
  for (int r = 0; r < rounds; ++r) {
    if (!chunks.Publish(nan) || !chunks.Publish(foreign_task) || !chunks.Publish(cut) || !requests.Publish(greedy)) return 4;
    std::this_thread::sleep_for(milliseconds(100));
  }
  Ready("done");
  std::this_thread::sleep_for(milliseconds(1000));
  return 0;
}

int RunForgeWeights(bus::Participant& p, uint64_t version, int copies, bool new_epoch) {
  bus::Subscriber<proto::WeightsSnapshot> weights(p, bus::topics::kWeights);
  bus::Publisher<proto::WeightsSnapshot> forged(p, bus::topics::kWeights);
  std::optional<proto::WeightsSnapshot> real;
  const auto deadline = std::chrono::steady_clock::now() + kGiveUp;
  while (!real && std::chrono::steady_clock::now() < deadline) real = weights.TakeLatest(milliseconds(100));
  if (!real) return 3;
  real->set_version(version);
  // A coherent forgery: λ's k never past the version (that alone is refused, iteration_ahead).
  real->set_learner_iteration(std::min<uint64_t>(real->learner_iteration(), version));
  if (new_epoch) {
    real->set_learner_epoch(real->learner_epoch() ^ 0x5bd1e995u);
    real->set_epoch_started_unix_ms(real->epoch_started_unix_ms() + 3'600'000);
  }
  Ready("forging");
  for (int k = 0; k < copies; ++k) {
    if (!forged.Publish(*real)) return 4;
    std::this_thread::sleep_for(milliseconds(100));
  }
  Ready("done");
  return 0;
}

int RunPublishWeights(bus::Participant& p, uint64_t version, int copies) {
  bus::Publisher<proto::WeightsSnapshot> out(p, bus::topics::kWeights);
  Ready("publishing");
  for (int k = 0; k < copies; ++k) {
    if (!out.Publish(testing::ExampleWeights(version, 1000))) return 4;
    std::this_thread::sleep_for(milliseconds(100));
  }
  Ready("done");
  return 0;
}

int RunCountWeights(bus::Participant& p, int seconds) {
  bus::Subscriber<proto::WeightsSnapshot> in(p, bus::topics::kWeights);
  Ready("listening");
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  uint64_t received = 0, newest = 0;
  while (std::chrono::steady_clock::now() < until) {
    for (const proto::WeightsSnapshot& w : in.Take(milliseconds(100))) {
      ++received;
      newest = std::max<uint64_t>(newest, w.version());
    }
  }
  std::printf("received %llu newest %llu\n", static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(newest));
  return 0;
}

}  // namespace
}  // namespace pse

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  pse::TuneAllocatorForLargeMessages();
  pse::Flags flags("bus_peer MODE ARGS", "Peer process of the bus tests.");
  flags.String("run", "", "run id").Int("domain", 0, "DDS domain")
      .String("security-dir", "", "DDS Security material (pse security init)").String("role", "", "identity to take")
      .Bool("unchecked", "present the identity without pse's own checks (an outsider's stack)");
  try {
    if (!flags.Parse(args)) return 0;
    const auto& pos = flags.positional();
    if (pos.empty()) return 2;
    pse::bus::BusOptions options;
    options.run_id = flags.GetString("run");
    options.domain_id = static_cast<uint32_t>(flags.GetInt("domain"));
    options.max_blocking = std::chrono::milliseconds(20000);
    if (!flags.GetString("security-dir").empty()) {
      options.security = pse::security::FilesForRole(flags.GetString("security-dir"), flags.GetString("role"));
      options.check_security_files = !flags.GetBool("unchecked");
    }
    pse::bus::Participant participant(options);
    const int rc = [&] {
      if (pos[0] == "echo" && pos.size() == 3) return pse::RunEcho(participant, pos[1], std::atoi(pos[2].c_str()));
      if (pos[0] == "weights" && pos.size() == 3) {
        return pse::RunWeights(participant, std::atoi(pos[1].c_str()), std::strtoull(pos[2].c_str(), nullptr, 10));
      }
      if (pos[0] == "stream" && pos.size() == 2) return pse::RunStream(participant, std::atoi(pos[1].c_str()));
      if (pos[0] == "garbage") return pse::RunGarbage(participant);
      if (pos[0] == "inject" && pos.size() == 3) return pse::RunInject(participant, pos[1], std::atoi(pos[2].c_str()));
      if ((pos[0] == "forge-weights" || pos[0] == "forge-epoch") && pos.size() == 3) {
        return pse::RunForgeWeights(participant, std::strtoull(pos[1].c_str(), nullptr, 10), std::atoi(pos[2].c_str()),
                                    pos[0] == "forge-epoch");
      }
      if (pos[0] == "publish-weights" && pos.size() == 3) {
        return pse::RunPublishWeights(participant, std::strtoull(pos[1].c_str(), nullptr, 10), std::atoi(pos[2].c_str()));
      }
      if (pos[0] == "count-weights" && pos.size() == 2) return pse::RunCountWeights(participant, std::atoi(pos[1].c_str()));
      if (pos[0] == "bad-episodes" && pos.size() == 2) return pse::RunBadEpisodes(participant, std::atoi(pos[1].c_str()));
      std::fprintf(stderr, "bus_peer: bad arguments\n");
      return 2;
    }();
    // Debian's Cyclone 0.10.2 sometimes crashes in its "gc" thread while
    // deleting a participant that holds DDS Security sessions (SIGSEGV in libc
    // or libcrypto after the work is done, about one exit in fifteen here; cf.
    // eclipse-cyclonedds/cyclonedds#1275 on that teardown): a secure peer leaves
    // without it, so a test reads the peer's own exit status.
    if (options.security) {
      std::fflush(stdout);
      std::fflush(stderr);
      std::_Exit(rc);
    }
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bus_peer: %s\n", e.what());
    return 1;
  }
}
