#include "replay/actor_credit.h"

#include <tuple>

namespace pse::replay {

void CreditPlanner::OnRequest(const proto::CreditRequest& request, Clock::time_point now) {
  if (request.actor_id().empty()) return;
  auto [it, added] = actors_.try_emplace(request.actor_id());
  Actor& a = it->second;
  if (added || a.incarnation != request.incarnation()) {
    // New to this replay (or restarted): what it already did is settled.
    a = Actor{};
    a.incarnation = request.incarnation();
    a.round_steps = request.round_steps();
    a.rounds_allowed = request.rounds_done();
    a.steps_arrived = request.rounds_done() * request.round_steps();
    a.rounds_reported = request.rounds_done();
    a.reported_since = now;
    a.last_report = now;
  }
  TakeReport(a, request.rounds_done(), now);
  a.last_seen = now;
}

void CreditPlanner::TakeReport(Actor& a, uint64_t rounds_done, Clock::time_point now) {
  // An actor waiting for credit re-reports every 250 ms. A gap of half the
  // settle time means this loop (or the actor) stalled, and chunks sent before
  // the report may still be queued behind it: the wait starts again.
  const bool heard_all_along = now - a.last_report <= options_.settle_after / 2;
  a.last_report = now;
  if (!heard_all_along && rounds_done == a.rounds_reported) ++settle_restarts_;
  if (rounds_done != a.rounds_reported || !heard_all_along) {
    a.rounds_reported = rounds_done;
    a.reported_since = now;
    return;
  }
  const uint64_t reported = a.rounds_reported * a.round_steps;
  if (now - a.reported_since >= options_.settle_after && reported > Settled(a)) {
    const uint64_t lost = reported - Settled(a);
    a.steps_written_off += lost;
    written_off_steps_ += lost;
  }
}

void CreditPlanner::OnChunk(const std::string& actor_id, uint64_t incarnation, uint64_t steps, Clock::time_point now) {
  auto it = actors_.find(actor_id);
  if (it == actors_.end()) return;  // Not paced by credit (or not yet known): nothing owed.
  // Sent before a restart, arriving after: the new incarnation owes its own. (0: an actor that does not stamp.)
  if (incarnation != 0 && incarnation != it->second.incarnation) return;
  it->second.steps_arrived += steps;
  it->second.last_seen = now;
}

bool CreditPlanner::Plan(uint64_t queued_steps, uint64_t wanted_steps, Clock::time_point now) {
  bool changed = false;
  for (auto it = actors_.begin(); it != actors_.end();) {  // Long gone (replicas get new ids): forget.
    if (now - it->second.last_seen > 4 * options_.actor_timeout) {
      it = actors_.erase(it);
      changed = true;
    } else {
      ++it;
    }
  }
  uint64_t covered = queued_steps;
  for (const auto& [id, a] : actors_) {
    if (Live(a, now)) covered += Outstanding(a);
  }
  while (covered < wanted_steps) {
    Actor* best = nullptr;
    for (auto& [id, a] : actors_) {
      if (!Live(a, now) || a.round_steps == 0) continue;
      if (best == nullptr ||
          std::make_tuple(Outstanding(a), a.grant_order) < std::make_tuple(Outstanding(*best), best->grant_order)) {
        best = &a;
      }
    }
    if (best == nullptr) break;  // No live actor: nothing to grant.
    ++best->rounds_allowed;
    best->grant_order = ++grants_made_;
    covered += best->round_steps;
    changed = true;
  }
  return changed;
}

proto::ActorCredit CreditPlanner::Grants() const {
  proto::ActorCredit out;
  out.set_run_id(options_.run_id);
  for (const auto& [id, a] : actors_) {
    proto::ActorCredit::Grant* g = out.add_grants();
    g->set_actor_id(id);
    g->set_incarnation(a.incarnation);
    g->set_rounds_allowed(a.rounds_allowed);
  }
  return out;
}

uint64_t CreditPlanner::FleetRoundSteps(Clock::time_point now) const {
  uint64_t steps = 0;
  for (const auto& [id, a] : actors_) {
    if (Live(a, now)) steps += a.round_steps;
  }
  return steps;
}

CreditStats CreditPlanner::stats(Clock::time_point now) const {
  CreditStats s;
  s.rounds_granted = grants_made_;
  s.written_off_steps = written_off_steps_;
  s.settle_restarts = settle_restarts_;
  for (const auto& [id, a] : actors_) {
    if (!Live(a, now)) continue;
    ++s.actors_live;
    s.outstanding_steps += Outstanding(a);
  }
  return s;
}

}  // namespace pse::replay
