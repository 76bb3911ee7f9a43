// The bus benchmark: trajectory-chunk throughput between two processes through
// the typed protobuf + envelope bus, against raw Cyclone sequence<octet>
// samples of the same bytes, measured side by side in the same run.
#pragma once

#include <cstdint>
#include <string>

#include "core/security/roles.h"

namespace pse::bench {

struct BusBenchOptions {
  uint32_t domain_id = 0;
  uint32_t messages = 2000;  // Per round and mode.
  uint32_t rounds = 5;       // Each round measures raw, then protobuf; best round counts.
  uint32_t chunk_steps = 100;  // Steps per chunk (one formation-change episode chunk).
  // DDS Security material with a role "bench" (BenchSecurityGrant): both
  // processes join with it, so every sample is encrypted. Empty: plain bus.
  std::string security_dir;
};

// The grant of the benchmark's own role: publish and subscribe pse_bench_*.
security::RoleGrant BenchSecurityGrant();

struct BusBenchResult {
  size_t message_bytes = 0;  // Serialised TrajectoryChunk size.
  double msgs_per_s = 0;     // Protobuf + envelope path.
  double mb_per_s = 0;
  double raw_msgs_per_s = 0; // Raw sequence<octet> baseline.
  double raw_mb_per_s = 0;
  double ratio() const { return raw_msgs_per_s > 0 ? msgs_per_s / raw_msgs_per_s : 0; }
  std::string Json() const;
};

// Runs the sender here and the receiver as a child process (`pse bench bus
// --receiver`), printing one progress line per round to stdout.
BusBenchResult RunBusBench(const BusBenchOptions& options);

// The receiver side; `run_id` pairs it with its sender. Returns an exit code.
int RunBusBenchReceiver(const BusBenchOptions& options, const std::string& run_id);

}  // namespace pse::bench
