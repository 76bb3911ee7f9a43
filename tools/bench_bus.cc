// pse bench bus: the bus benchmark (bench/bus_bench.h).
#include <stdlib.h>

#include <cstdio>
#include <filesystem>

#include "bench/bus_bench.h"
#include "core/error.h"
#include "core/flags.h"
#include "core/security/material.h"
#include "tools/commands.h"

namespace pse::tools {
namespace {

struct SecureBench {
  bench::BusBenchResult result;
};

// The same benchmark with both processes under DDS Security, on material made
// for it in a temporary folder (removed afterwards), one domain up.
SecureBench MeasureSecure(bench::BusBenchOptions options) {
  char pattern[] = "/tmp/pse-bench-security-XXXXXX";
  if (::mkdtemp(pattern) == nullptr) throw Error("bench: cannot make a temporary folder for the security material");
  options.security_dir = pattern;
  options.domain_id = options.domain_id == 230 ? 229 : options.domain_id + 1;
  security::MaterialOptions material;
  material.out_dir = options.security_dir;
  material.grants = {bench::BenchSecurityGrant()};
  material.validity = security::ValidForDays(1);
  material.partition = "bench-*";  // The benchmark's run ids (bench/bus_bench.cc).
  security::WriteSecurityMaterial(material);
  SecureBench secure;
  try {
    secure.result = bench::RunBusBench(options);
  } catch (...) {
    std::filesystem::remove_all(options.security_dir);
    throw;
  }
  std::filesystem::remove_all(options.security_dir);
  return secure;
}

}  // namespace

int BenchBus(const Args& args) {
  Flags flags("pse bench bus",
              "Streams formation-change trajectory chunks from this process to a child process\n"
              "over loopback DDS, through the protobuf + envelope bus and as raw Cyclone\n"
              "sequence<octet> samples of the same bytes, alternating in the same run. The\n"
              "last line is JSON: msgs_per_s, mb_per_s and ratio = bus / raw throughput.");
  flags.Bool("json", "end with one JSON line (always printed; kept for scripts)")
      .Int("messages", 2000, "messages per round and mode")
      .Int("rounds", 5, "rounds; the best round of each mode counts")
      .Int("steps", 100, "environment steps per chunk")
      .Int("domain", 0, "DDS domain id")
      .Bool("secure", "also measure the bus under DDS Security (encrypted) and print secure / plain")
      .Bool("receiver", "internal: run as the receiving process")
      .String("run", "", "internal: run id shared with the sender")
      .String("security-dir", "", "internal: the sender's DDS Security material");
  if (!flags.Parse(args)) return 0;
  bench::BusBenchOptions options;
  options.domain_id = static_cast<uint32_t>(flags.GetInt("domain"));
  options.messages = static_cast<uint32_t>(flags.GetInt("messages"));
  options.rounds = static_cast<uint32_t>(flags.GetInt("rounds"));
  options.chunk_steps = static_cast<uint32_t>(flags.GetInt("steps"));
  if (options.messages == 0 || options.rounds == 0 || options.chunk_steps == 0) {
    throw Error("--messages, --rounds and --steps must be positive");
  }
  options.security_dir = flags.GetString("security-dir");
  if (flags.GetBool("receiver")) return bench::RunBusBenchReceiver(options, flags.GetString("run"));
  const bench::BusBenchResult result = bench::RunBusBench(options);
  std::printf("bus: %.0f msg/s, %.1f MB/s through the bus; raw DDS %.0f msg/s; ratio %.3f (target >= 0.7)\n",
              result.msgs_per_s, result.mb_per_s, result.raw_msgs_per_s, result.ratio());
  if (!flags.GetBool("secure")) {
    std::printf("%s\n", result.Json().c_str());
    return 0;
  }
  // Another domain: one identity per process and domain (core/bus/participant.h).
  const SecureBench secure = MeasureSecure(options);
  std::printf("secure bus: %.0f msg/s, %.1f MB/s; secure / plain %.3f\n", secure.result.msgs_per_s,
              secure.result.mb_per_s, secure.result.msgs_per_s / result.msgs_per_s);
  std::printf("{\"bench\": \"bus_secure\", \"message_bytes\": %zu, \"plain_msgs_per_s\": %.6g, "
              "\"secure_msgs_per_s\": %.6g, \"plain_mb_per_s\": %.6g, \"secure_mb_per_s\": %.6g, \"ratio\": %.6g}\n",
              result.message_bytes, result.msgs_per_s, secure.result.msgs_per_s, result.mb_per_s,
              secure.result.mb_per_s, secure.result.msgs_per_s / result.msgs_per_s);
  return 0;
}

}  // namespace pse::tools
