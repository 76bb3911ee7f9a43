#include "quantifier/quantifier_service.h"

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "quantifier/quantifier_loop.h"

namespace pse::quantifier {
namespace {

using std::chrono::milliseconds;

class BusChunkSource : public ChunkSource {
 public:
  explicit BusChunkSource(bus::Participant& p) : subscriber_(p, bus::topics::kTrajectories) {}
  void Poll(size_t max, const std::function<void(const proto::TrajectoryChunk&)>& each) override {
    subscriber_.TakeEach(milliseconds(0), max, each);
  }

 private:
  bus::Subscriber<proto::TrajectoryChunk> subscriber_;
};

class BusWeightsSource : public rollout::WeightsSource {
 public:
  explicit BusWeightsSource(bus::Participant& p) : subscriber_(p, bus::topics::kWeights) {}
  std::optional<proto::WeightsSnapshot> Poll() override { return subscriber_.TakeLatest(milliseconds(0)); }

 private:
  bus::Subscriber<proto::WeightsSnapshot> subscriber_;
};

class BusEstimateSink : public EstimateSink {
 public:
  explicit BusEstimateSink(bus::Participant& p) : publisher_(p, bus::topics::kSymmetry) {}
  bool Publish(const proto::SymmetryEstimate& e) override { return publisher_.Publish(e); }

 private:
  bus::Publisher<proto::SymmetryEstimate> publisher_;
};

// The loop's stats and newest estimate as Prometheus series: the one place
// the quantifier's metrics are named.
class QuantifierMetrics {
 public:
  explicit QuantifierMetrics(prometheus::Registry& registry)
      : degree_(prometheus::BuildGauge().Name("pse_symmetry_degree").Help("Windowed mean symmetry degree D (the one λ follows).").Register(registry)),
        degree_eq3_(prometheus::BuildGauge().Name("pse_symmetry_degree_eq3").Help("Windowed mean of the paper's Eq. 3 (next states, independent noise).").Register(registry).Add({})),
        degree_std_(prometheus::BuildGauge().Name("pse_symmetry_degree_std").Help("Spread of D over the window.").Register(registry).Add({})),
        lambda_(prometheus::BuildGauge().Name("pse_lambda").Help("PSE coefficients published.").Register(registry)),
        lambda_element_(prometheus::BuildGauge().Name("pse_lambda_element").Help("PSE coefficients per group element.").Register(registry)),
        bound_(prometheus::BuildGauge().Name("pse_symmetry_bound").Help("Proposition-1 bound.").Register(registry).Add({})),
        regime_(prometheus::BuildGauge().Name("pse_symmetry_regime").Help("1 = partial symmetry (C1), 2 = none (C2).").Register(registry).Add({})),
        samples_(prometheus::BuildCounter().Name("pse_quantifier_samples_total").Help("(s, a) samples evaluated.").Register(registry).Add({})),
        rejected_(prometheus::BuildCounter()
                      .Name("pse_quantifier_rejected_total")
                      .Help("Chunks or samples not measured, by reason: bad_state, no_state, too_short, other_config (another "
                            "task or level: its D would be wrong; chunks); "
                            "replay_failed, skipped (samples: the simulator failed, newer ones pushed them out). "
                            "Only these climbing and pse_quantifier_samples_total flat: D no longer moves.")
                      .Register(registry)),
        publishes_(prometheus::BuildCounter()
                       .Name("pse_quantifier_publishes_total")
                       .Help("Estimates published, by result (failed: the bus timed out).")
                       .Register(registry)) {
    // Each labelled counter found once: Export runs on every pass of the loop.
    const std::pair<const char*, uint64_t QuantifierStats::*> rejections[] = {
        {"bad_state", &QuantifierStats::chunks_bad_state}, {"replay_failed", &QuantifierStats::replay_failed},
        {"no_state", &QuantifierStats::chunks_no_state},   {"too_short", &QuantifierStats::chunks_too_short},
        {"other_config", &QuantifierStats::chunks_other_config}, {"skipped", &QuantifierStats::samples_skipped}};
    for (const auto& [reason, total] : rejections) tallies_.push_back({&rejected_.Add({{"reason", reason}}), total});
    tallies_.push_back({&publishes_.Add({{"result", "published"}}), &QuantifierStats::published});
    tallies_.push_back({&publishes_.Add({{"result", "failed"}}), &QuantifierStats::publish_failed});
    tallies_.push_back({&samples_, &QuantifierStats::samples});
  }

  void Export(const QuantifierStats& s, const proto::SymmetryEstimate& e,
              const std::vector<symmetry::GroupElement>& elements) {
    for (const Tally& t : tallies_) {
      if (s.*t.total > exported_.*t.total) t.counter->Increment(static_cast<double>(s.*t.total - exported_.*t.total));
      exported_.*t.total = s.*t.total;
    }
    if (e.per_element_size() == 0) return;  // No estimate yet.
    // A new estimate is made once per publish period, published or not: the
    // gauges (a label lookup each) are set then, not on every pass.
    const uint64_t made = s.published + s.publish_failed;
    if (made == estimates_exported_) return;
    estimates_exported_ = made;
    for (int r = 0; r < e.per_element_size() && r < static_cast<int>(elements.size()); ++r) {
      const std::string element = elements[static_cast<size_t>(r)].Label();
      degree_.Add({{"element", element}}).Set(e.per_element(r).d_mean());
      lambda_element_.Add({{"schedule", "augment"}, {"element", element}}).Set(e.per_element(r).lambda_augment());
      lambda_element_.Add({{"schedule", "loss"}, {"element", element}}).Set(e.per_element(r).lambda_loss());
    }
    degree_.Add({{"element", "all"}}).Set(e.d_mean());
    degree_eq3_.Set(e.d_eq3_mean());
    degree_std_.Set(e.d_std());
    lambda_.Add({{"schedule", "augment"}}).Set(e.lambda_augment());
    lambda_.Add({{"schedule", "loss"}}).Set(e.lambda_loss());
    bound_.Set(e.bound());
    regime_.Set(e.regime() == proto::C2_NONE ? 2 : 1);
  }

 private:
  // A counter and the stats total it follows.
  struct Tally {
    prometheus::Counter* counter;
    uint64_t QuantifierStats::*total;
  };

  prometheus::Family<prometheus::Gauge>& degree_;
  prometheus::Gauge& degree_eq3_;
  prometheus::Gauge& degree_std_;
  prometheus::Family<prometheus::Gauge>& lambda_;
  prometheus::Family<prometheus::Gauge>& lambda_element_;
  prometheus::Gauge& bound_;
  prometheus::Gauge& regime_;
  prometheus::Counter& samples_;
  prometheus::Family<prometheus::Counter>& rejected_;
  prometheus::Family<prometheus::Counter>& publishes_;
  std::vector<Tally> tallies_;
  QuantifierStats exported_;  // The totals the counters hold.
  uint64_t estimates_exported_ = 0;  // Estimates made (published + failed) when the gauges were last set.
};

}  // namespace

void RunQuantifierService(ServiceContext& ctx) {
  const proto::ExperimentConfig& config = ctx.config();
  ctx.StartMetrics(static_cast<uint16_t>(config.services().quantifier_metrics_port()));
  QuantifierMetrics metrics(ctx.metrics().registry());
  BusChunkSource chunks(ctx.bus());
  BusWeightsSource weights(ctx.bus());
  BusEstimateSink sink(ctx.bus());
  QuantifierOptions options;
  options.config = config;
  options.on_weights_refused = [&ctx](const std::string& reason, const std::string& detail) {
    ctx.bus().stats().RecordDrop(bus::topics::kWeights.name, reason, detail);
  };
  QuantifierLoop loop(std::move(options), &chunks, &weights, &sink);
  spdlog::info("quantifier: {} level {}, D = {}, horizon {}, window {}, {:.1f} samples/s", loop.window().task_name(),
               config.level(), loop.window().options().degree.Name(), loop.window().options().horizon,
               config.symmetry().window(), loop.samples_per_second());

  uint64_t publish_failed = 0;
  bool warned = false;
  while (!ctx.stopping()) {
    const bool measured = loop.RunOnce();
    const QuantifierStats& s = loop.stats();
    if (s.publish_failed > publish_failed) spdlog::warn("quantifier: publishing an estimate timed out");
    publish_failed = s.publish_failed;
    if (!warned && s.replay_failed > 0) {
      spdlog::warn("quantifier: cannot replay a sample: {}; further ones are only counted", s.first_replay_error);
      warned = true;
    }
    metrics.Export(s, loop.last_estimate(), loop.window().elements());
    if (!measured) ctx.SleepFor(5);
  }
  spdlog::info("quantifier: stopping after {} samples", loop.stats().samples);
}

}  // namespace pse::quantifier
