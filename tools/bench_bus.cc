// pse bench bus: the bus benchmark (bench/bus_bench.h).
#include <cstdio>

#include "bench/bus_bench.h"
#include "core/error.h"
#include "core/flags.h"
#include "tools/commands.h"

namespace pse::tools {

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
      .Bool("receiver", "internal: run as the receiving process")
      .String("run", "", "internal: run id shared with the sender");
  if (!flags.Parse(args)) return 0;
  bench::BusBenchOptions options;
  options.domain_id = static_cast<uint32_t>(flags.GetInt("domain"));
  options.messages = static_cast<uint32_t>(flags.GetInt("messages"));
  options.rounds = static_cast<uint32_t>(flags.GetInt("rounds"));
  options.chunk_steps = static_cast<uint32_t>(flags.GetInt("steps"));
  if (options.messages == 0 || options.rounds == 0 || options.chunk_steps == 0) {
    throw Error("--messages, --rounds and --steps must be positive");
  }
  if (flags.GetBool("receiver")) return bench::RunBusBenchReceiver(options, flags.GetString("run"));
  const bench::BusBenchResult result = bench::RunBusBench(options);
  std::printf("bus: %.0f msg/s, %.1f MB/s through the bus; raw DDS %.0f msg/s; ratio %.3f (target >= 0.7)\n",
              result.msgs_per_s, result.mb_per_s, result.raw_msgs_per_s, result.ratio());
  std::printf("%s\n", result.Json().c_str());
  return 0;
}

}  // namespace pse::tools
