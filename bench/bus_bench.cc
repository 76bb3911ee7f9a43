#include "bench/bus_bench.h"

#include <dds/dds.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/chunk_fixture.h"
#include "core/bus/publisher.h"
#include "core/bus/qos_internal.h"
#include "core/bus/raw_endpoint.h"
#include "core/bus/subscriber.h"
#include "core/error.h"
#include "core/process.h"
#include "proto/envelope.h"

namespace pse::bench {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr char kChunkTopic[] = "pse_bench_chunks";
constexpr char kRawTopic[] = "pse_bench_raw";
constexpr char kAckTopic[] = "pse_bench_ack";
constexpr char kAckType[] = "pse.bench.Ack";
const bus::Topic<proto::TrajectoryChunk> kBenchChunks{kChunkTopic, bus::QosProfile::kStream};

// The baseline: plain Cyclone samples of type RawBytes, same QoS as the bus.
class RawBytesChannel {
 public:
  RawBytesChannel(bus::Participant& participant, bool writer) {
    topic_ = dds_create_topic(participant.dds_participant(), &pse_wire_RawBytes_desc, kRawTopic,
                              nullptr, nullptr);
    bus::QosPtr qos = bus::MakeEndpointQos(bus::QosProfile::kStream, participant.options());
    endpoint_ = writer ? dds_create_writer(participant.dds_publisher(), topic_, qos.get(), nullptr)
                       : dds_create_reader(participant.dds_subscriber(), topic_, qos.get(), nullptr);
    if (topic_ < 0 || endpoint_ < 0) throw Error("bench: cannot create the raw DDS channel");
    if (!writer) {
      condition_ = dds_create_readcondition(endpoint_, DDS_ANY_STATE);
      waitset_ = dds_create_waitset(participant.dds_participant());
      dds_waitset_attach(waitset_, condition_, 0);
    }
  }
  ~RawBytesChannel() {
    if (waitset_ > 0) dds_delete(waitset_);
    if (condition_ > 0) dds_delete(condition_);
    dds_delete(endpoint_);
    dds_delete(topic_);
  }

  void Write(const std::string& bytes) {
    pse_wire_RawBytes sample{};
    sample.payload._buffer = reinterpret_cast<uint8_t*>(const_cast<char*>(bytes.data()));
    sample.payload._length = sample.payload._maximum = static_cast<uint32_t>(bytes.size());
    sample.payload._release = false;
    if (dds_write(endpoint_, &sample) != DDS_RETCODE_OK) throw Error("bench: raw write failed");
  }

  bool WaitMatched(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      dds_publication_matched_status_t status{};
      if (dds_get_publication_matched_status(endpoint_, &status) == DDS_RETCODE_OK &&
          status.current_count > 0) {
        return true;
      }
      std::this_thread::sleep_for(milliseconds(5));
    }
    return false;
  }

  // Takes what is there (waiting up to `timeout`); returns samples taken.
  size_t Take(milliseconds timeout) {
    dds_attach_t attached = 0;
    dds_waitset_wait(waitset_, &attached, 1, DDS_MSECS(timeout.count()));
    void* samples[64] = {nullptr};
    dds_sample_info_t infos[64];
    const dds_return_t n = dds_take(endpoint_, samples, infos, 64, 64);
    if (n <= 0) return 0;
    size_t valid = 0;
    for (dds_return_t i = 0; i < n; ++i) valid += infos[i].valid_data ? 1 : 0;
    dds_return_loan(endpoint_, samples, n);
    return valid;
  }

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t endpoint_ = 0;
  dds_entity_t condition_ = 0;
  dds_entity_t waitset_ = 0;
};

bus::BusOptions BenchBusOptions(const BusBenchOptions& bench, const std::string& run_id) {
  bus::BusOptions options;
  options.domain_id = bench.domain_id;
  options.run_id = run_id;
  options.max_blocking = milliseconds(30000);
  if (!bench.security_dir.empty()) options.security = security::FilesForRole(bench.security_dir, "bench");
  return options;
}

bool WaitAck(bus::RawSubscriber& acks, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (acks.Take(milliseconds(100), 1, [](const uint8_t*, size_t) { return true; }) > 0) return true;
  }
  return false;
}

}  // namespace

security::RoleGrant BenchSecurityGrant() { return {"bench", {"pse_bench_*"}, {"pse_bench_*"}}; }

std::string BusBenchResult::Json() const {
  std::ostringstream out;
  out.precision(6);
  out << "{\"bench\": \"bus\", \"message_bytes\": " << message_bytes
      << ", \"msgs_per_s\": " << msgs_per_s << ", \"mb_per_s\": " << mb_per_s
      << ", \"raw_msgs_per_s\": " << raw_msgs_per_s << ", \"raw_mb_per_s\": " << raw_mb_per_s
      << ", \"ratio\": " << ratio() << "}";
  return out.str();
}

BusBenchResult RunBusBench(const BusBenchOptions& options) {
  const std::string run_id = "bench-" + std::to_string(::getpid());
  std::vector<std::string> receiver_argv = {
      SelfExecutable(), "bench", "bus", "--receiver", "--run", run_id, "--domain", std::to_string(options.domain_id),
      "--messages", std::to_string(options.messages), "--rounds", std::to_string(options.rounds), "--steps",
      std::to_string(options.chunk_steps)};
  if (!options.security_dir.empty()) receiver_argv.insert(receiver_argv.end(), {"--security-dir", options.security_dir});
  ChildProcess receiver(receiver_argv, SpawnOptions::CapturingStdout());

  bus::Participant participant(BenchBusOptions(options, run_id));
  bus::Publisher<proto::TrajectoryChunk> chunks(participant, kBenchChunks);
  RawBytesChannel raw(participant, /*writer=*/true);
  bus::RawSubscriber acks(participant, kAckTopic, bus::QosProfile::kStream, kAckType);
  if (!receiver.WaitForLine("ready", milliseconds(30000)) ||
      !chunks.WaitForSubscribers(1, milliseconds(30000)) || !raw.WaitMatched(milliseconds(30000))) {
    throw Error("bench: the receiver process did not come up within 30 s");
  }

  ChunkShape shape;
  shape.steps = options.chunk_steps;
  const proto::TrajectoryChunk chunk = MakeChunk(shape, /*seed=*/7, 0);
  const std::string bytes = chunk.SerializeAsString();
  BusBenchResult result;
  result.message_bytes = bytes.size();
  std::printf("bus bench%s: %u messages of %zu bytes per round, %u rounds (raw DDS vs protobuf+envelope)\n",
              options.security_dir.empty() ? "" : " (DDS Security)", options.messages, bytes.size(), options.rounds);

  for (uint32_t round = 0; round < options.rounds; ++round) {
    double rates[2] = {0, 0};
    for (int mode = 0; mode < 2; ++mode) {
      const auto start = Clock::now();
      for (uint32_t i = 0; i < options.messages; ++i) {
        if (mode == 0) {
          raw.Write(bytes);
        } else if (!chunks.Publish(chunk)) {
          throw Error("bench: publishing a chunk timed out");
        }
      }
      if (!WaitAck(acks, milliseconds(120000))) throw Error("bench: the receiver did not acknowledge a round");
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      rates[mode] = options.messages / seconds;
    }
    result.raw_msgs_per_s = std::max(result.raw_msgs_per_s, rates[0]);
    result.msgs_per_s = std::max(result.msgs_per_s, rates[1]);
    std::printf("  round %u: raw %.0f msg/s (%.1f MB/s), protobuf %.0f msg/s (%.1f MB/s), ratio %.3f\n",
                round + 1, rates[0], rates[0] * bytes.size() / 1e6, rates[1],
                rates[1] * bytes.size() / 1e6, rates[1] / rates[0]);
    std::fflush(stdout);
  }
  result.raw_mb_per_s = result.raw_msgs_per_s * bytes.size() / 1e6;
  result.mb_per_s = result.msgs_per_s * bytes.size() / 1e6;
  // The receiver exits by itself after the last round.
  std::optional<int> code = receiver.Wait(milliseconds(15000));
  if (!code) code = receiver.Stop();
  if (*code != 0) std::printf("  (receiver exited with code %d)\n", *code);
  return result;
}

int RunBusBenchReceiver(const BusBenchOptions& options, const std::string& run_id) {
  bus::Participant participant(BenchBusOptions(options, run_id));
  bus::Subscriber<proto::TrajectoryChunk> chunks(participant, kBenchChunks);
  RawBytesChannel raw(participant, /*writer=*/false);
  bus::RawPublisher acks(participant, kAckTopic, bus::QosProfile::kStream);
  std::printf("ready\n");
  std::fflush(stdout);
  if (!acks.WaitForSubscribers(1, milliseconds(30000))) return 2;
  uint64_t checksum = 0;
  for (uint32_t round = 0; round < options.rounds; ++round) {
    for (int mode = 0; mode < 2; ++mode) {
      uint64_t received = 0;
      const auto deadline = Clock::now() + milliseconds(120000);
      while (received < options.messages) {
        if (Clock::now() > deadline) return 3;
        // The bus side parses every chunk fully and reads it, as a replay service would.
        received += mode == 0 ? raw.Take(milliseconds(100))
                              : chunks.TakeEach(milliseconds(100), 64, [&](const proto::TrajectoryChunk& c) {
                                  checksum += c.chunk_seq() + static_cast<uint64_t>(c.states_size());
                                });
      }
      const uint64_t tag = round * 2 + mode;
      if (!acks.Write({run_id, kAckType, reinterpret_cast<const uint8_t*>(&tag), sizeof(tag)})) return 4;
    }
  }
  return checksum > 0 ? 0 : 5;
}

}  // namespace pse::bench
