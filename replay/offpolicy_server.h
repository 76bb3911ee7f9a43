// The off-policy replay's work (QMIX, MADDPG), without any transport: actors'
// whole episodes go into the OffPolicyTable (bounded in episodes and bytes,
// FIFO); learners' requests for N episodes are answered with N uniformly
// sampled ones; the samples-per-insert limiter keeps both sides in step:
// episodes it holds back wait in a bounded queue (then the oldest are
// dropped, counted), requests it holds back wait (counted). Chunks that are
// not whole episodes of the run's task are rejected and counted, and so is an
// episode byte-identical to one the table holds or took (restored ones too):
// none is inserted twice. Every episode is in the EpisodeLedger. The DDS
// service (replay_service.cc) plugs bus endpoints in and maps the stats to
// Prometheus; tests plug fakes. With TableCheckpoints the table is saved
// every services.replay_checkpoint_every seconds and a new server starts
// from the newest save, each saved episode checked again as a new one would
// be. Not thread-safe: one thread runs it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <unordered_set>

#include "proto/config.pb.h"
#include "replay/chunk_check.h"
#include "replay/ledger.h"
#include "replay/offpolicy_table.h"
#include "replay/pending_requests.h"
#include "replay/request_check.h"
#include "replay/replay_endpoints.h"
#include "replay/table_checkpoint.h"
#include "sim/task_spec.h"

namespace pse::replay {

struct OffPolicyServerStats {
  std::map<std::string, uint64_t> rejected;  // Chunks, by reason (chunk_check.h's reject::…).
  uint64_t inserted = 0;                     // Episodes stored.
  uint64_t inserted_steps = 0;
  uint64_t limiter_overflow = 0;   // Waiting episodes dropped: the learner is far behind.
  uint64_t insert_waits = 0;       // Passes the limiter held inserts back.
  uint64_t sample_waits = 0;       // Requests the limiter held back (each counted once).
  UnservedRequests requests;       // Refused: for env steps, 0 episodes or more than the table holds.
  uint64_t served = 0;             // Episodes sent.
  uint64_t batches = 0;            // Sent (refusals are not batches).
  uint64_t evicted = 0;            // Pushed out of the table by either bound.
  uint64_t size = 0, bytes = 0;    // Stored now.
  double size_steps = 0;           // Stored now, from the mean episode length.
  uint64_t restored = 0;           // Episodes a restart took back from the newest table save.
  EpisodeLedger ledger;            // Where every received or restored episode went.
  TableCheckpoints::Stats saves;   // The table's saves (all 0 without checkpoints).
};

class OffPolicyServer {
 public:
  using Clock = PendingRequests::Clock;
  // Not owned; inbox and outbox may not be null, checkpoints may (nothing
  // saved or restored). Restores the table from `checkpoints` (see
  // TableCheckpoints::Restore for what it throws). `now`: the server's clock
  // (a waiting request's silence).
  OffPolicyServer(const proto::ExperimentConfig& config, const sim::TaskSpec& task, ReplayInbox* inbox,
                  ReplayOutbox* outbox, TableCheckpoints* checkpoints = nullptr,
                  std::function<Clock::time_point()> now = [] { return Clock::now(); });

  void RunOnce();  // Waits only as long as the inbox's polls do (see OnPolicyServer::RunOnce).
  void Close() { table_.Close(); }

  const OffPolicyServerStats& stats() const { return stats_; }
  size_t capacity() const { return table_.capacity(); }
  size_t batch_size() const { return batch_size_; }

 private:
  void OnChunk(const proto::TrajectoryChunk& c);
  // Why `c` may not be stored (a chunk_check.h reject::… reason), or "".
  std::string Refusal(const proto::TrajectoryChunk& c, std::string* detail) const;
  void InsertWaiting();
  void Serve();
  void Reject(const std::string& reason, const std::string& from, const std::string& detail);
  // Remembers `c` as taken; false if an identical episode was taken already.
  bool Remember(const proto::TrajectoryChunk& c);

  proto::ExperimentConfig config_;
  sim::TaskSpec task_;
  ChunkSpec spec_;
  ReplayInbox* inbox_;
  ReplayOutbox* outbox_;
  TableCheckpoints* checkpoints_;
  std::function<Clock::time_point()> now_;
  size_t batch_size_;
  RateLimiterOptions limiter_;
  OffPolicyTable table_;
  size_t queue_bound_;
  std::deque<proto::TrajectoryChunk> waiting_;
  std::string waits_counted_for_;  // The request whose wait is already counted.
  std::optional<uint64_t> learner_version_;  // Newest in the learners' requests.
  // Hashes of the serialised episodes taken, newest last, at most twice
  // the table's capacity (older ones are long evicted).
  std::deque<uint64_t> taken_order_;
  std::unordered_set<uint64_t> taken_;
  uint64_t evicted_before_ = 0;  // The table's evictions while it was restored (not this run's).
  OffPolicyServerStats stats_;
  RequestIntake intake_;  // After table_: it takes the capacity.
};

}  // namespace pse::replay
