#include "replay/replay_metrics.h"

namespace pse::replay {
namespace {

// Advances `counter` to `total` from what it already carries.
void Advance(prometheus::Counter& counter, uint64_t total, uint64_t* exported) {
  if (total > *exported) counter.Increment(static_cast<double>(total - *exported));
  *exported = total;
}

prometheus::Family<prometheus::Counter>& Counters(prometheus::Registry& r, const std::string& name, const std::string& help) {
  return prometheus::BuildCounter().Name(name).Help(help).Register(r);
}

prometheus::Family<prometheus::Gauge>& Gauges(prometheus::Registry& r, const std::string& name, const std::string& help) {
  return prometheus::BuildGauge().Name(name).Help(help).Register(r);
}

}  // namespace

ReplayMetrics::ReplayMetrics(prometheus::Registry& registry, Kind kind)
    : dropped_(Counters(registry, "pse_replay_dropped_total", "Chunks not stored, by reason.")),
      inserts_(Counters(registry, "pse_replay_inserts_total", "Chunks stored.").Add({})),
      served_(Counters(registry, "pse_replay_samples_total", "Chunks served to learners.").Add({})),
      batches_(Counters(registry, "pse_replay_batches_total", "Batches served.").Add({})),
      requests_refused_(
          Counters(registry, "pse_replay_requests_refused_total", "Sample requests that cannot be served.").Add({})),
      requests_dropped_(Counters(registry, "pse_replay_requests_dropped_total",
                                 "Sample requests dropped unserved, by reason: silent (not re-sent for 2 s: the learner "
                                 "died or restarted), repeat (re-sent after it was served).")),
      size_(Gauges(registry, "pse_replay_size", "Stored data.")),
      ledger_(kind == Kind::kOnPolicy
                  ? std::make_shared<LedgerExport>("pse_replay_ledger_chunks",
                                                   "Where the chunks this replay received went (received = the sum of the others).")
                  : std::make_shared<LedgerExport>("pse_replay_ledger_episodes",
                                                   "Where the episodes this replay received or restored went (received + "
                                                   "restored = the sum of the others).")) {
  if (kind == Kind::kOnPolicy) {
    steps_ = &Counters(registry, "pse_replay_steps_total", "Env steps of the chunks received, by where they went.");
    credit_actors_ = &Gauges(registry, "pse_replay_credit_actors", "Actors paced by credit now.").Add({});
    credit_outstanding_ =
        &Gauges(registry, "pse_replay_credit_outstanding_steps", "Env steps granted to actors and not yet arrived.").Add({});
    credit_rounds_ = &Counters(registry, "pse_replay_credit_rounds_total", "Rounds granted to actors.").Add({});
    credit_written_off_ = &Counters(registry, "pse_replay_credit_written_off_steps_total",
                                    "Env steps actors reported stepping whose chunks never arrived (a failed send, a "
                                    "lost chunk), written off once the actor's count stood still for 2 s so that "
                                    "credit keeps flowing.")
                               .Add({});
    credit_settle_restarts_ = &Counters(registry, "pse_replay_credit_settle_restarts_total",
                                        "Waits to write off an actor's lost steps started again because its reports "
                                        "had a gap of over 1 s (the replay's loop stalled); climbing steadily, nothing "
                                        "is written off and lost steps stay owed.")
                                   .Add({});
  } else {
    limiter_waits_ = &Counters(registry, "pse_replay_limiter_waits_total", "Inserts and samples the rate limiter held back.");
    table_saves_ = &Counters(registry, "pse_replay_table_saves_total", "Saves of the table to disk, by result.");
    table_save_seconds_ = &Gauges(registry, "pse_replay_table_save_seconds", "Time the last save of the table took.").Add({});
    table_restored_ =
        &Gauges(registry, "pse_replay_table_restored_episodes", "Episodes this replay took back from the newest save.").Add({});
  }
}

void ReplayMetrics::Rejected(const std::map<std::string, uint64_t>& by_reason) {
  for (const auto& [reason, n] : by_reason) Advance(dropped_.Add({{"reason", reason}}), n, &exported_.rejected[reason]);
}

void ReplayMetrics::Requests(const UnservedRequests& r) {
  Advance(requests_refused_, r.refused, &exported_.requests.refused);
  Advance(requests_dropped_.Add({{"reason", "silent"}}), r.dropped_silent, &exported_.requests.dropped_silent);
  Advance(requests_dropped_.Add({{"reason", "repeat"}}), r.dropped_repeat, &exported_.requests.dropped_repeat);
}

void ReplayMetrics::Export(const OnPolicyServerStats& s) {
  Rejected(s.rejected);
  OnPolicyStats& was = exported_.buffer;
  const OnPolicyStats& b = s.buffer;
  Advance(inserts_, b.inserted, &was.inserted);
  Advance(dropped_.Add({{"reason", "stale"}}), b.dropped_stale, &was.dropped_stale);
  Advance(dropped_.Add({{"reason", "full"}}), b.dropped_full, &was.dropped_full);
  Advance(served_, s.ledger.served, &exported_.served);
  Advance(batches_, s.batches, &exported_.batches);
  Requests(s.requests);
  // The actors' work in env steps, where it went (the stale share is what flow control keeps small).
  if (steps_ != nullptr) {
    Advance(steps_->Add({{"entry", "received"}}), s.received_steps, &exported_.received_steps);
    Advance(steps_->Add({{"entry", "rejected"}}), s.rejected_steps, &exported_.rejected_steps);
    Advance(steps_->Add({{"entry", "dropped_stale"}}), b.dropped_stale_steps, &was.dropped_stale_steps);
    Advance(steps_->Add({{"entry", "dropped_full"}}), b.dropped_full_steps, &was.dropped_full_steps);
    Advance(steps_->Add({{"entry", "served"}}), b.served_steps, &was.served_steps);
    credit_actors_->Set(static_cast<double>(s.credit.actors_live));
    credit_outstanding_->Set(static_cast<double>(s.credit.outstanding_steps));
    Advance(*credit_rounds_, s.credit.rounds_granted, &exported_.rounds);
    Advance(*credit_written_off_, s.credit.written_off_steps, &exported_.written_off);
    Advance(*credit_settle_restarts_, s.credit.settle_restarts, &exported_.settle_restarts);
  }
  size_.Add({{"unit", "chunks"}}).Set(static_cast<double>(b.size_chunks));
  size_.Add({{"unit", "steps"}}).Set(static_cast<double>(b.size_steps));
  size_.Add({{"unit", "bytes"}}).Set(static_cast<double>(b.size_bytes));
  ledger_->Set(s.ledger.Entries());
}

void ReplayMetrics::Export(const OffPolicyServerStats& s) {
  Rejected(s.rejected);
  Advance(inserts_, s.inserted, &exported_.inserted);
  Advance(dropped_.Add({{"reason", "limiter_overflow"}}), s.limiter_overflow, &exported_.overflow);
  Advance(dropped_.Add({{"reason", "evicted"}}), s.evicted, &exported_.evicted);
  Advance(served_, s.served, &exported_.served);
  Advance(batches_, s.batches, &exported_.batches);
  Requests(s.requests);
  if (limiter_waits_ != nullptr) {
    Advance(limiter_waits_->Add({{"op", "insert"}}), s.insert_waits, &exported_.insert_waits);
    Advance(limiter_waits_->Add({{"op", "sample"}}), s.sample_waits, &exported_.sample_waits);
    Advance(table_saves_->Add({{"result", "saved"}}), s.saves.saves, &exported_.saves);
    Advance(table_saves_->Add({{"result", "failed"}}), s.saves.failures, &exported_.save_failures);
    table_save_seconds_->Set(s.saves.last_seconds);
    table_restored_->Set(static_cast<double>(s.restored));
  }
  size_.Add({{"unit", "chunks"}}).Set(static_cast<double>(s.size));
  size_.Add({{"unit", "steps"}}).Set(s.size_steps);
  size_.Add({{"unit", "bytes"}}).Set(static_cast<double>(s.bytes));
  ledger_->Set(s.ledger.Entries());
}

}  // namespace pse::replay
