// The on-policy replay's work, without any transport: check each arriving
// chunk (chunk_check.h) and queue it in the OnPolicyBuffer; answer the
// learners' sample requests in the order they first asked, each batch from
// fresh chunks no other learner gets; and pace the actors with credit
// (actor_credit.h) so that what is queued and being stepped covers the
// waiting requests and services.prefetch_batches more. Every chunk is
// accounted for in the Ledger. The DDS service (replay_service.cc) plugs bus
// endpoints into the inbox and outbox and maps the stats to Prometheus; tests
// plug fakes and move the clock by hand. Not thread-safe: one thread runs it.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "proto/config.pb.h"
#include "replay/actor_credit.h"
#include "replay/chunk_check.h"
#include "replay/learner_versions.h"
#include "replay/ledger.h"
#include "replay/onpolicy_buffer.h"
#include "replay/pending_requests.h"
#include "replay/request_check.h"
#include "replay/replay_endpoints.h"
#include "sim/task_spec.h"

namespace pse::replay {

struct OnPolicyServerStats {
  OnPolicyStats buffer;  // Stored, dropped (stale, full) and served, in chunks and env steps.
  CreditStats credit;
  Ledger ledger;         // Where every received chunk went.
  std::map<std::string, uint64_t> rejected;  // Chunks, by reason (chunk_check.h's reject::…).
  uint64_t received_steps = 0;
  uint64_t rejected_steps = 0;
  uint64_t batches = 0;  // Sent.
  UnservedRequests requests;  // Refused: from a learner of another kind, or for nothing.
  uint64_t credit_publish_failed = 0;
};

class OnPolicyServer {
 public:
  using Clock = std::chrono::steady_clock;
  // A learner silent this much longer than the newest request no longer sets
  // the lag window (learner_versions.h): far longer than any update between a
  // live learner's requests, short enough that a learner resumed from an older
  // checkpoint gets batches soon.
  static constexpr std::chrono::seconds kLearnerSilence{10};
  // Not owned; neither may be null. `now`: the server's clock (credit timing).
  OnPolicyServer(const proto::ExperimentConfig& config, const sim::TaskSpec& task, ReplayInbox* inbox,
                 ReplayOutbox* outbox, std::function<Clock::time_point()> now = [] { return Clock::now(); });

  // Takes what arrived, serves what can be served, plans and (when changed,
  // or once a second) sends credit. Waits only as long as the inbox's polls
  // do (the bus's: up to 5 ms until a chunk or a request arrives, the service
  // loop's one pause).
  void RunOnce();
  void Close() { buffer_.Close(); }

  const OnPolicyServerStats& stats() const { return stats_; }
  // What staleness is judged by: the newest version of the learners heard from lately.
  std::optional<uint64_t> learner_version() const { return learner_versions_.current(); }

 private:
  void OnChunk(const proto::TrajectoryChunk& c);
  void Serve();
  void PaceActors(Clock::time_point now);
  void Reject(const proto::TrajectoryChunk& c, const std::string& reason, const std::string& detail);

  proto::ExperimentConfig config_;
  ChunkSpec spec_;
  ReplayInbox* inbox_;
  ReplayOutbox* outbox_;
  std::function<Clock::time_point()> now_;
  OnPolicyBuffer buffer_;
  CreditPlanner credit_;
  bool fresh_batches_;
  uint64_t batch_steps_;
  Clock::time_point next_credit_publish_;
  LearnerVersions learner_versions_{kLearnerSilence};
  OnPolicyServerStats stats_;
  RequestIntake intake_;
};

}  // namespace pse::replay
