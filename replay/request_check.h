// Learners' sample requests arriving at the replay service: checked, refused
// with the reason, or queued for a batch. A MAPPO learner asks for env steps,
// QMIX and MADDPG for whole episodes; a request of the other kind comes from a
// learner started with another config's algorithm under this run id, and is
// answered with the reason (SampleBatch.error) instead of data that learner
// cannot train on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "proto/replay.pb.h"
#include "replay/pending_requests.h"
#include "replay/replay_endpoints.h"

namespace pse::replay {

// Why a replay cannot serve `request`, in words for the learner's error and
// the replay's log; "" if it can. `table_capacity`: an off-policy replay's
// (whole episodes, at most that many); nullopt: an on-policy one (env steps).
// Thread-safe.
std::string RequestRefusal(const proto::SampleRequest& request, std::optional<size_t> table_capacity);

// A server's answers to the requests it refuses: each counted, the first from
// each learner logged (a waiting learner re-sends every second), the reason
// sent back with no chunks. Not thread-safe.
class RequestRefusals {
 public:
  // `outbox` is not owned and may not be null.
  RequestRefusals(std::string run_id, ReplayOutbox* outbox) : run_id_(std::move(run_id)), outbox_(outbox) {}

  void Refuse(const proto::SampleRequest& request, const std::string& why);
  uint64_t count() const { return count_; }

 private:
  std::string run_id_;
  ReplayOutbox* outbox_;
  std::set<std::string> learners_;
  uint64_t count_ = 0;
};

// Both servers' way from the bus to their queue: each request refused
// (RequestRefusal, answered by RequestRefusals) or shown to the server and
// queued (PendingRequests), then the silent ones dropped. Not thread-safe.
class RequestIntake {
 public:
  using Clock = PendingRequests::Clock;
  // `outbox` is not owned and may not be null; `table_capacity` as RequestRefusal's.
  RequestIntake(std::string run_id, ReplayOutbox* outbox, std::optional<size_t> table_capacity)
      : table_capacity_(table_capacity), refusals_(std::move(run_id), outbox) {}

  // `accepted` sees each request that will be queued, before it is: a
  // learner's version counts only from a request this server can serve (one
  // of the other kind counts another clock).
  void Take(std::vector<proto::SampleRequest> requests, Clock::time_point now,
            const std::function<void(const proto::SampleRequest&)>& accepted);

  // The requests waiting for a batch, in the order they are served.
  PendingRequests& queue() { return pending_; }
  const PendingRequests& queue() const { return pending_; }
  UnservedRequests unserved() const { return {refusals_.count(), pending_.dropped_silent(), pending_.dropped_repeats()}; }

 private:
  std::optional<size_t> table_capacity_;
  RequestRefusals refusals_;
  PendingRequests pending_;  // One per learner rank.
};

}  // namespace pse::replay
