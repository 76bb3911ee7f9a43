#include "quantifier/quantifier_service.h"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <random>

#include "rollout/weights_gate.h"
#include "core/bus/publisher.h"
#include "core/bus/subscriber.h"
#include "core/bus/topics.h"
#include "rollout/symmetry_estimator.h"
#include "sim/make_env.h"
#include "symmetry/schedule.h"

namespace pse::quantifier {
namespace {

using std::chrono::milliseconds;

struct Sample {
  proto::SimStateData state;
  std::vector<Eigen::MatrixXf> actions;
};

// The first `horizon` joint actions of a chunk, or none if it is too short.
std::vector<Eigen::MatrixXf> ChunkActions(const proto::TrajectoryChunk& c, int horizon) {
  std::vector<Eigen::MatrixXf> out;
  const int n = static_cast<int>(c.num_agents()), d = static_cast<int>(c.action_dim());
  if (static_cast<int>(c.num_steps()) < horizon || c.actions_size() < horizon * n * d) return out;
  for (int t = 0; t < horizon; ++t) {
    Eigen::MatrixXf a(n, d);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < d; ++k) a(i, k) = c.actions((t * n + i) * d + k);
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

void RunQuantifierService(ServiceContext& ctx) {
  const proto::ExperimentConfig& config = ctx.config();
  ctx.StartMetrics(static_cast<uint16_t>(config.services().quantifier_metrics_port()));
  auto& registry = ctx.metrics().registry();
  auto& degree = prometheus::BuildGauge().Name("pse_symmetry_degree").Help("Windowed mean symmetry degree D (the one λ follows).").Register(registry);
  auto& degree_eq3 = prometheus::BuildGauge().Name("pse_symmetry_degree_eq3").Help("Windowed mean of the paper's Eq. 3 (next states, independent noise).").Register(registry).Add({});
  auto& degree_std = prometheus::BuildGauge().Name("pse_symmetry_degree_std").Help("Spread of D over the window.").Register(registry).Add({});
  auto& lambda = prometheus::BuildGauge().Name("pse_lambda").Help("PSE coefficients published.").Register(registry);
  auto& lambda_element = prometheus::BuildGauge().Name("pse_lambda_element").Help("PSE coefficients per group element.").Register(registry);
  auto& bound = prometheus::BuildGauge().Name("pse_symmetry_bound").Help("Proposition-1 bound.").Register(registry).Add({});
  auto& regime = prometheus::BuildGauge().Name("pse_symmetry_regime").Help("1 = partial symmetry (C1), 2 = none (C2).").Register(registry).Add({});
  auto& evaluated = prometheus::BuildCounter().Name("pse_quantifier_samples_total").Help("(s, a) samples evaluated.").Register(registry).Add({});
  auto& rejected = prometheus::BuildCounter().Name("pse_quantifier_rejected_total").Help("Samples that could not be replayed.").Register(registry);

  // The same task, group, horizon and D definition as `pse quantify --config`.
  const rollout::QuantifyOptions options = rollout::QuantifyOptionsFromConfig(config);
  auto task = sim::MakeTask(options.task, options.env);
  rollout::PairedRollout pair(task, options.env);
  const auto elements = symmetry::NonIdentityElements(options.dihedral, task->spec().num_agents);
  const int horizon = options.horizon;
  const size_t window = config.symmetry().window();
  const symmetry::ScheduleParams schedule = symmetry::ScheduleFromConfig(config);
  const rollout::DegreeDefinition definition = options.degree;

  bus::Subscriber<proto::TrajectoryChunk> chunks(ctx.bus(), bus::topics::kTrajectories);
  bus::Subscriber<proto::WeightsSnapshot> weights(ctx.bus(), bus::topics::kWeights);
  rollout::WeightsGate gate(config.services().max_version_jump());  // The actors' rules for whose weights count.
  bus::Publisher<proto::SymmetryEstimate> out(ctx.bus(), bus::topics::kSymmetry);
  std::deque<Sample> pending;
  std::vector<std::deque<double>> d_window(elements.size());
  std::deque<double> d_eq3, gaps, deltas;
  std::mt19937_64 rng(config.seed() * 31337u + 7);
  uint64_t k = 0, total = 0;
  bool warned = false;
  auto next_publish = std::chrono::steady_clock::now();
  // Rate limit: the window turns over once every ten publish periods, which
  // takes window / (10 · period) samples per second; the rest of the CPU
  // belongs to the actors and the learner.
  const double samples_per_s = std::max(1.0, window / (10.0 * config.symmetry().publish_period_s()));
  const auto sample_interval = std::chrono::duration<double>(1.0 / samples_per_s);
  auto next_sample = std::chrono::steady_clock::now();
  spdlog::info("quantifier: {} level {}, D = {}, horizon {}, window {}", task->spec().name, config.level(),
               definition.Name(), horizon, window);

  while (!ctx.stopping()) {
    chunks.TakeEach(milliseconds(5), 256, [&](const proto::TrajectoryChunk& c) {
      if (c.sim_states_size() == 0 || c.sim_states(0).step() != 0) return;
      Sample s;
      if (!s.state.ParseFromString(c.sim_states(0).data())) {
        rejected.Add({{"reason", "bad_state"}}).Increment();
        return;
      }
      s.actions = ChunkActions(c, horizon);
      if (s.actions.empty()) return;
      pending.push_back(std::move(s));
      if (pending.size() > 16) pending.pop_front();  // Keep the newest: never fall behind the stream.
    });
    if (auto w = weights.TakeLatest(milliseconds(0))) {
      // k sets λ = D·e^{−βk}: a forged snapshot with a huge version would switch PSE off.
      std::string reason, detail;
      switch (gate.Check(*w, &reason, &detail)) {
        case rollout::WeightsGate::Verdict::kAdopt:
          gate.Adopt(*w);
          k = w->learner_iteration();
          break;
        case rollout::WeightsGate::Verdict::kNotNewer:
          break;
        case rollout::WeightsGate::Verdict::kRefuse:
          ctx.bus().stats().RecordDrop(bus::topics::kWeights.name, reason, detail);
          break;
      }
    }
    if (std::chrono::steady_clock::now() < next_sample) ctx.SleepFor(5);
    while (!pending.empty() && std::chrono::steady_clock::now() >= next_sample) {
      next_sample += std::chrono::duration_cast<std::chrono::steady_clock::duration>(sample_interval);
      if (next_sample < std::chrono::steady_clock::now()) next_sample = std::chrono::steady_clock::now();
      Sample s = std::move(pending.back());
      pending.pop_back();
      try {
        for (size_t r = 0; r < elements.size(); ++r) {
          const rollout::PairedRollout::Degrees o = pair.Measure(s.state, s.actions, elements[r], definition, rng);
          d_window[r].push_back(o.d);
          if (d_window[r].size() > window) d_window[r].pop_front();
          d_eq3.push_back(o.d_eq3);
          if (d_eq3.size() > window) d_eq3.pop_front();
          gaps.push_back(o.reward_gap);
          if (gaps.size() > window) gaps.pop_front();
          if (config.level() > 0) {  // δ as pse quantify computes it.
            deltas.push_back(rollout::TransitionMmd(pair, s.state, s.actions, elements[r], 4, rng));
            if (deltas.size() > window) deltas.pop_front();
          }
        }
        evaluated.Increment();
        ++total;
      } catch (const std::exception& e) {
        rejected.Add({{"reason", "replay_failed"}}).Increment();
        if (!warned) spdlog::warn("quantifier: cannot replay a sample: {}; further ones are only counted", e.what());
        warned = true;
      }
    }
    if (total == 0 || std::chrono::steady_clock::now() < next_publish) continue;
    next_publish = std::chrono::steady_clock::now() + milliseconds(static_cast<int>(1000 * config.symmetry().publish_period_s()));
    std::vector<double> all, d_per_element;
    proto::SymmetryEstimate e;
    e.set_run_id(config.run_id());
    for (size_t r = 0; r < elements.size(); ++r) {
      const std::vector<double> v(d_window[r].begin(), d_window[r].end());
      all.insert(all.end(), v.begin(), v.end());
      const symmetry::MeanStd m = symmetry::Summarize(v);
      auto* el = e.add_per_element();
      el->set_quarter_turns(static_cast<uint32_t>(elements[r].quarter_turns()));
      el->set_reflected(elements[r].reflected());
      el->set_d_mean(m.mean);
      el->set_d_std(m.std);
      el->set_samples(m.n);
      d_per_element.push_back(m.mean);
      degree.Add({{"element", elements[r].Label()}}).Set(m.mean);
    }
    const symmetry::MeanStd m = symmetry::Summarize(all);
    const symmetry::Lambdas lam = symmetry::ComputeElementLambdas(schedule, m.mean, d_per_element, k);
    for (int r = 0; r < e.per_element_size(); ++r) {
      auto* el = e.mutable_per_element(r);
      el->set_lambda_augment(lam.AugmentFor(static_cast<size_t>(r)));
      el->set_lambda_loss(lam.LossFor(static_cast<size_t>(r)));
      const std::string element = elements[static_cast<size_t>(r)].Label();
      lambda_element.Add({{"schedule", "augment"}, {"element", element}}).Set(el->lambda_augment());
      lambda_element.Add({{"schedule", "loss"}, {"element", element}}).Set(el->lambda_loss());
    }
    e.set_d_mean(m.mean);
    e.set_d_std(m.std);
    e.set_d_eq3_mean(symmetry::Summarize(std::vector<double>(d_eq3.begin(), d_eq3.end())).mean);
    e.set_definition(definition.Name());
    e.set_sample_count(m.n);
    e.set_lambda_augment(lam.augment);
    e.set_lambda_loss(lam.loss);
    e.set_learner_iteration(k);
    e.set_regime(lam.partial_symmetry ? proto::C1_PARTIAL : proto::C2_NONE);
    e.set_epsilon(symmetry::Summarize(std::vector<double>(gaps.begin(), gaps.end())).mean);
    e.set_delta(deltas.empty() ? 0.0 : symmetry::Summarize(std::vector<double>(deltas.begin(), deltas.end())).mean);
    e.set_bound(symmetry::Proposition1Bound(e.epsilon(), e.delta(), config.mappo().gamma()));
    e.set_horizon(static_cast<uint32_t>(horizon));
    e.set_created_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::system_clock::now().time_since_epoch()).count());
    if (!out.Publish(e)) spdlog::warn("quantifier: publishing an estimate timed out");
    degree.Add({{"element", "all"}}).Set(m.mean);
    degree_eq3.Set(e.d_eq3_mean());
    degree_std.Set(m.std);
    lambda.Add({{"schedule", "augment"}}).Set(lam.augment);
    lambda.Add({{"schedule", "loss"}}).Set(lam.loss);
    bound.Set(e.bound());
    regime.Set(lam.partial_symmetry ? 1 : 2);
  }
  spdlog::info("quantifier: stopping after {} samples", total);
}

}  // namespace pse::quantifier
