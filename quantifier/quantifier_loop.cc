#include "quantifier/quantifier_loop.h"

#include <algorithm>
#include <utility>

#include "core/error.h"

namespace pse::quantifier {
namespace {

// Rate limit: the window turns over once every ten publish periods, which
// takes window / (10 · period) samples per second; the rest of the CPU
// belongs to the actors and the learner.
double SamplesPerSecond(const proto::SymmetryConfig& s) {
  return std::max(1.0, s.window() / (10.0 * s.publish_period_s()));
}

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

QuantifierLoop::QuantifierLoop(QuantifierOptions options, ChunkSource* chunks, rollout::WeightsSource* weights,
                               EstimateSink* sink)
    : options_(std::move(options)),
      chunks_(chunks),
      weights_(weights),
      sink_(sink),
      window_(options_.config, /*measure_delta=*/true),
      gate_(rollout::WeightsGateOptionsFromConfig(options_.config)),
      samples_per_s_(SamplesPerSecond(options_.config.symmetry())),
      sample_interval_(Seconds(1.0 / samples_per_s_)),
      publish_period_(Seconds(options_.config.symmetry().publish_period_s())),
      next_sample_(options_.now()),
      next_publish_(next_sample_) {
  if (chunks_ == nullptr || weights_ == nullptr || sink_ == nullptr) throw Error("quantifier loop: null endpoint");
}

bool QuantifierLoop::RunOnce() {
  TakeChunks();
  FollowLearner();
  const Clock::time_point now = options_.now();
  const bool measured = MeasureDue(now);
  PublishIfDue(now);
  return measured;
}

void QuantifierLoop::TakeChunks() {
  const rollout::QuantifyOptions& mine = window_.options();
  chunks_->Poll(256, [&](const proto::TrajectoryChunk& c) {
    // Replayed under this config's noise, another task's or level's state gives a plausible, wrong D.
    if (c.task() != mine.task || c.level() != mine.env.level) {
      ++stats_.chunks_other_config;
      return;
    }
    SymmetrySample s;
    SampleRejection rejection = SampleRejection::kBadState;
    try {
      rejection = SampleOfChunk(c, mine.horizon, &s);
    } catch (const std::exception&) {  // One chunk, whatever it holds, must not stop the service (bad_alloc, say).
    }
    switch (rejection) {
      case SampleRejection::kNone:
        pending_.push_back(std::move(s));
        if (pending_.size() > kPending) {  // Keep the newest: never fall behind the stream.
          pending_.pop_front();
          ++stats_.samples_skipped;
        }
        break;
      case SampleRejection::kBadState:
        ++stats_.chunks_bad_state;
        break;
      case SampleRejection::kNoState:  // Actors that record none.
        ++stats_.chunks_no_state;
        break;
      case SampleRejection::kTooShort:
        ++stats_.chunks_too_short;
        break;
    }
  });
}

void QuantifierLoop::FollowLearner() {
  const std::optional<proto::WeightsSnapshot> w = weights_->Poll();
  if (!w) return;
  // k sets λ = D·e^{−βk}: a forged snapshot with a huge version would switch PSE off.
  std::string reason, detail;
  switch (gate_.Check(*w, &reason, &detail)) {
    case rollout::WeightsGate::Verdict::kAdopt:
      gate_.Adopt(*w);
      stats_.learner_iteration = w->learner_iteration();
      break;
    case rollout::WeightsGate::Verdict::kNotNewer:
      break;
    case rollout::WeightsGate::Verdict::kRefuse:
      if (options_.on_weights_refused) options_.on_weights_refused(reason, detail);
      break;
  }
}

bool QuantifierLoop::MeasureDue(Clock::time_point now) {
  bool any = false;
  while (!pending_.empty() && now >= next_sample_) {
    next_sample_ = std::max(next_sample_ + sample_interval_, now);
    const SymmetrySample s = std::move(pending_.back());  // The newest: D where the policy is now.
    pending_.pop_back();
    any = true;
    try {
      window_.Measure(s);
      ++stats_.samples;
    } catch (const std::exception& e) {
      ++stats_.replay_failed;
      if (stats_.first_replay_error.empty()) stats_.first_replay_error = e.what();
    }
  }
  return any;
}

void QuantifierLoop::PublishIfDue(Clock::time_point now) {
  if (!window_.ready() || now < next_publish_) return;  // A restored window may be ready at once.
  next_publish_ = now + publish_period_;
  last_ = window_.Estimate(stats_.learner_iteration);
  last_.set_created_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::system_clock::now().time_since_epoch()).count());
  if (sink_->Publish(last_)) {
    ++stats_.published;
  } else {
    ++stats_.publish_failed;
  }
}

}  // namespace pse::quantifier
