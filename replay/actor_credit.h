// Flow control of on-policy actors: the replay grants each actor rounds it
// may step, so that what is queued plus what is being stepped covers the
// learners' waiting requests and `prefetch_steps` more — and no more. On-policy
// data is worth something only within the learner's lag window; an actor that
// ran ahead would make steps that age out unused (Reverb's rate limiter blocks
// writers for the same reason; IMPALA and SEED bound their queues).
//
// Grants are cumulative counts per actor incarnation, so a lost, repeated or
// late message changes nothing. What an actor still owes is measured by the
// steps of its chunks that arrived, not by its own report, so a report that
// overtakes its chunks cannot cause a second grant. Once an actor's count of
// rounds done has stood still for `settle_after`, heard all along (a replay
// whose loop stalled restarts the wait), every chunk it sent has had time to
// arrive, and steps still missing are written off as lost (a send that failed,
// a chunk the bus dropped): without that, each loss would stay owed for good,
// and enough of them would stop every grant, the learner waiting on actors
// that wait on credit. (While an actor keeps stepping, a loss only makes it
// look more indebted; it is settled when its credit runs out and it waits.)
// An actor silent for `actor_timeout` is taken for gone, and what it owed is
// granted to others.
//
// Rounds go one at a time to the live actor that owes the fewest steps (ties:
// the one granted longest ago), so a fleet shares the work in turn.
// Transport-free and not thread-safe: the replay's one loop owns it.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>

#include "proto/replay.pb.h"

namespace pse::replay {

struct CreditOptions {
  std::string run_id;
  std::chrono::milliseconds actor_timeout{5000};
  // Far longer than a chunk takes to arrive on a busy replay (its loop takes
  // every chunk before it reads the reports), short enough that a loss costs
  // the learner a moment, not the run.
  std::chrono::milliseconds settle_after{2000};
};

struct CreditStats {
  uint64_t actors_live = 0;        // Now.
  uint64_t rounds_granted = 0;     // Ever, over all actors.
  uint64_t outstanding_steps = 0;  // Granted and not yet arrived, live actors only (now).
  uint64_t written_off_steps = 0;  // Ever: reported stepped, never arrived (a lost chunk that turns up later still counts).
  // Ever: waits to write off restarted because an actor's reports had a gap
  // (the replay loop stalled). Always climbing: nothing is written off.
  uint64_t settle_restarts = 0;
};

class CreditPlanner {
 public:
  using Clock = std::chrono::steady_clock;

  explicit CreditPlanner(CreditOptions options) : options_(std::move(options)) {}

  // An actor's report: registers it, or starts its count afresh if it is a new
  // incarnation. A replay that restarted learns what the actor did so far.
  void OnRequest(const proto::CreditRequest& request, Clock::time_point now);

  // `steps` env steps of one of `actor_id`'s chunks arrived (accepted or not).
  // A chunk of another incarnation (sent before a restart) counts for none;
  // incarnation 0, an unstamped chunk, counts for the actor's current one.
  void OnChunk(const std::string& actor_id, uint64_t incarnation, uint64_t steps, Clock::time_point now);

  // Grants rounds until queued + outstanding ≥ wanted. True if any grant
  // changed (publish Grants() then). Forgets actors silent past the timeout.
  bool Plan(uint64_t queued_steps, uint64_t wanted_steps, Clock::time_point now);

  // Every live actor's grant; learner_version is the caller's to set.
  proto::ActorCredit Grants() const;

  // Env steps of one round of each live actor, summed: what FRESH prefetches.
  uint64_t FleetRoundSteps(Clock::time_point now) const;

  CreditStats stats(Clock::time_point now) const;

 private:
  struct Actor {
    uint64_t incarnation = 0;
    uint64_t round_steps = 0;      // Fixed for an incarnation (its config's).
    uint64_t rounds_allowed = 0;
    uint64_t steps_arrived = 0;    // Of its chunks, this incarnation.
    uint64_t steps_written_off = 0;
    uint64_t rounds_reported = 0;  // Its own rounds_done, newest report…
    Clock::time_point reported_since{};  // …first reported then…
    Clock::time_point last_report{};     // …last heard then.
    uint64_t grant_order = 0;      // When it was last granted (a counter).
    Clock::time_point last_seen{};
  };
  bool Live(const Actor& a, Clock::time_point now) const { return now - a.last_seen <= options_.actor_timeout; }
  // Steps owed no more: arrived or written off, but never more than it
  // reported (a lost chunk that turns up after all is not counted twice) or
  // than arrived (a report ahead of its chunks settles nothing — except that a
  // lost chunk that turned up stands in for the chunks of one report ahead of
  // them, until they come: chunks carry no round to tell them apart).
  static uint64_t Settled(const Actor& a) {
    return std::min(a.steps_arrived + a.steps_written_off, std::max(a.steps_arrived, a.rounds_reported * a.round_steps));
  }
  static uint64_t Outstanding(const Actor& a) {
    const uint64_t granted = a.rounds_allowed * a.round_steps;
    return granted > Settled(a) ? granted - Settled(a) : 0;
  }
  // Takes the actor's report; writes off what it sent and never arrived once
  // its count has stood still for settle_after.
  void TakeReport(Actor& a, uint64_t rounds_done, Clock::time_point now);

  CreditOptions options_;
  std::map<std::string, Actor> actors_;  // By actor id.
  uint64_t grants_made_ = 0;
  uint64_t written_off_steps_ = 0;
  uint64_t settle_restarts_ = 0;
};

}  // namespace pse::replay
