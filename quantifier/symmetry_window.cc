#include "quantifier/symmetry_window.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <utility>

#include "core/error.h"
#include "sim/make_env.h"
#include "symmetry/degree.h"
#include "symmetry/schedule.h"

namespace pse::quantifier {
namespace {

constexpr int kDeltaDraws = 4;  // Next-state draws per side for δ, as pse quantify takes.

void Trim(std::deque<double>& window, size_t capacity) {
  while (window.size() > capacity) window.pop_front();
}

void Push(std::deque<double>& window, double value, size_t capacity) {
  window.push_back(value);
  Trim(window, capacity);
}

double MeanOf(const std::deque<double>& values) {
  return symmetry::Summarize(std::vector<double>(values.begin(), values.end())).mean;
}

}  // namespace

const char* RejectionName(SampleRejection r) {
  switch (r) {
    case SampleRejection::kNone: return "none";
    case SampleRejection::kNoState: return "no_state";
    case SampleRejection::kBadState: return "bad_state";
    case SampleRejection::kTooShort: return "too_short";
  }
  return "unknown";
}

SampleRejection SampleOfChunk(const proto::TrajectoryChunk& c, int horizon, SymmetrySample* out) {
  if (c.sim_states_size() == 0) return SampleRejection::kNoState;
  // Every size here is the sender's, and a forged chunk's may be huge: their
  // product is checked for overflow (three 32-bit sizes exceed 64 bits), so
  // what is allocated below is never more than the chunk holds.
  const int64_t n = c.num_agents(), d = c.action_dim(), steps = c.num_steps(), from = c.sim_states(0).step();
  int64_t total = 0;
  if (n < 1 || d < 1 || __builtin_mul_overflow(steps, n, &total) || __builtin_mul_overflow(total, d, &total) ||
      c.actions_size() != total) {
    return SampleRejection::kBadState;
  }
  if (c.dones_size() != 0 && c.dones_size() != steps) return SampleRejection::kBadState;
  if (horizon < 1 || from >= steps) return SampleRejection::kTooShort;
  if (from + horizon > steps) {
    // Fewer than H actions left (a state an off-policy actor kept near its episode's end): usable
    // if the episode ends among them, where the sample is cut in any case.
    bool ends = false;
    for (int64_t t = from; t < steps && !ends; ++t) ends = t < c.dones_size() && c.dones(static_cast<int>(t));
    if (!ends) return SampleRejection::kTooShort;
  }
  if (!out->state.ParseFromString(c.sim_states(0).data())) return SampleRejection::kBadState;
  out->actions.clear();
  for (int64_t t = from; t < from + horizon; ++t) {
    Eigen::MatrixXf a(n, d);
    for (int64_t i = 0; i < n; ++i)
      for (int64_t k = 0; k < d; ++k) a(i, k) = c.actions(static_cast<int>((t * n + i) * d + k));
    out->actions.push_back(std::move(a));
    if (t < c.dones_size() && c.dones(static_cast<int>(t))) break;  // The next actions are the next episode's.
  }
  return SampleRejection::kNone;
}

SymmetrySample SampleOfBatch(const rollout::RolloutBatch& b, int env, int horizon) {
  if (static_cast<int>(b.sim_states.size()) != b.envs) throw Error("symmetry sample: the batch recorded no simulator states");
  if (env < 0 || env >= b.envs) throw Error("symmetry sample: no environment " + std::to_string(env));
  const rollout::RecordedSimState& recorded = b.sim_states[static_cast<size_t>(env)];
  if (recorded.step < 0 || recorded.step + horizon > b.steps) {
    throw Error("symmetry sample: a state at step " + std::to_string(recorded.step) + " of " + std::to_string(b.steps) +
                " steps leaves fewer than the horizon's " + std::to_string(horizon) + " actions");
  }
  SymmetrySample s;
  s.state = recorded.state;
  for (int t = recorded.step; t < recorded.step + horizon; ++t) {
    s.actions.push_back(b.actions.middleRows((t * b.envs + env) * b.agents, b.agents));
    if (b.dones(t * b.envs + env) > 0.5f) break;  // The next actions are the next episode's.
  }
  return s;
}

SymmetryWindow::SymmetryWindow(const proto::ExperimentConfig& config, bool measure_delta)
    : config_(config),
      options_(rollout::QuantifyOptionsFromConfig(config)),
      pair_(sim::MakeTask(options_.task, options_.env), options_.env),
      elements_(symmetry::NonIdentityElements(options_.dihedral, pair_.spec().num_agents)),
      measure_delta_(measure_delta && config.level() > 0),
      window_(std::max<size_t>(1, config.symmetry().window())),
      min_samples_(std::max<uint64_t>(1, config.symmetry().min_samples())),
      d_(elements_.size()),
      rng_(config.seed() * 31337u + 7) {}

void SymmetryWindow::Measure(const SymmetrySample& s) {
  // Everything first, then the windows: a replay that fails halfway pushes nothing.
  std::vector<rollout::PairedRollout::Degrees> degrees;
  std::vector<double> deltas;
  for (const symmetry::GroupElement& g : elements_) {
    degrees.push_back(pair_.Measure(s.state, s.actions, g, options_.degree, rng_));
    if (measure_delta_) deltas.push_back(rollout::TransitionMmd(pair_, s.state, s.actions, g, kDeltaDraws, rng_));
    const rollout::PairedRollout::Degrees& last = degrees.back();
    // A saved state the simulator cannot hold (forged: velocities near the float limit) steps to inf, and
    // one NaN in the window would make every estimate one the learner refuses until it aged out.
    if (!std::isfinite(last.d) || !std::isfinite(last.d_eq3) || !std::isfinite(last.reward_gap) ||
        (!deltas.empty() && !std::isfinite(deltas.back()))) {
      throw Error("the paired rollout gave a non-finite degree (a saved state outside what the simulator can step?)");
    }
  }
  // D_eq3, ε and δ pool every element's values: `window` samples of them, as D's per-element windows hold.
  const size_t pooled = pooled_capacity();
  for (size_t r = 0; r < elements_.size(); ++r) {
    Push(d_[r], degrees[r].d, window_);
    Push(d_eq3_, degrees[r].d_eq3, pooled);
    Push(gaps_, degrees[r].reward_gap, pooled);
  }
  for (double delta : deltas) Push(deltas_, delta, pooled);
  ++measured_;
}

double SymmetryWindow::D() const {
  std::vector<double> all;
  for (const auto& w : d_) all.insert(all.end(), w.begin(), w.end());
  return symmetry::Summarize(all).mean;
}

std::vector<double> SymmetryWindow::DPerElement() const {
  std::vector<double> out;
  for (const auto& w : d_) out.push_back(MeanOf(w));
  return out;
}

std::string SymmetryWindow::SaveState() const {
  std::ostringstream out;
  out << std::setprecision(17) << "pse-symmetry-window 1 " << elements_.size() << ' ' << measured_ << '\n' << rng_ << '\n';
  auto put = [&out](const std::deque<double>& w) {
    out << w.size();
    for (double v : w) out << ' ' << v;
    out << '\n';
  };
  for (const auto& w : d_) put(w);
  put(d_eq3_);
  put(gaps_);
  put(deltas_);
  return out.str();
}

void SymmetryWindow::RestoreState(const std::string& text) {
  std::istringstream in(text);
  std::string magic;
  int version = 0;
  size_t elements = 0;
  uint64_t measured = 0;
  std::mt19937_64 rng;
  in >> magic >> version >> elements >> measured >> rng;
  if (!in || magic != "pse-symmetry-window" || version != 1 || elements != elements_.size()) {
    throw Error("symmetry window: the saved state is not a window of " + std::to_string(elements_.size()) +
                " group elements");
  }
  auto get = [&in](std::deque<double>* w) {
    size_t n = 0;
    in >> n;
    w->clear();
    for (size_t i = 0; i < n && in; ++i) {
      double v = 0;
      in >> v;
      w->push_back(v);
    }
  };
  std::vector<std::deque<double>> d(elements_.size());
  std::deque<double> d_eq3, gaps, deltas;
  for (auto& w : d) get(&w);
  get(&d_eq3);
  get(&gaps);
  get(&deltas);
  if (!in) throw Error("symmetry window: the saved state is cut short");
  // A window saved under a larger symmetry.window keeps the newest values this one holds.
  const size_t pooled = pooled_capacity();
  for (auto& w : d) Trim(w, window_);
  for (auto* w : {&d_eq3, &gaps, &deltas}) Trim(*w, pooled);
  d_ = std::move(d);
  d_eq3_ = std::move(d_eq3);
  gaps_ = std::move(gaps);
  deltas_ = std::move(deltas);
  rng_ = rng;
  measured_ = measured;
}

proto::SymmetryEstimate SymmetryWindow::Estimate(uint64_t k) const {
  proto::SymmetryEstimate e;
  e.set_run_id(config_.run_id());
  std::vector<double> all, d_per_element;
  for (size_t r = 0; r < elements_.size(); ++r) {
    const std::vector<double> v(d_[r].begin(), d_[r].end());
    all.insert(all.end(), v.begin(), v.end());
    const symmetry::MeanStd m = symmetry::Summarize(v);
    auto* el = e.add_per_element();
    el->set_quarter_turns(static_cast<uint32_t>(elements_[r].quarter_turns()));
    el->set_reflected(elements_[r].reflected());
    el->set_d_mean(m.mean);
    el->set_d_std(m.std);
    el->set_samples(m.n);
    d_per_element.push_back(m.mean);
  }
  const symmetry::MeanStd m = symmetry::Summarize(all);
  const symmetry::Lambdas lam =
      symmetry::ComputeElementLambdas(symmetry::ScheduleFromConfig(config_), m.mean, d_per_element, k);
  for (int r = 0; r < e.per_element_size(); ++r) {
    e.mutable_per_element(r)->set_lambda_augment(lam.AugmentFor(static_cast<size_t>(r)));
    e.mutable_per_element(r)->set_lambda_loss(lam.LossFor(static_cast<size_t>(r)));
  }
  e.set_d_mean(m.mean);
  e.set_d_std(m.std);
  e.set_d_eq3_mean(MeanOf(d_eq3_));
  e.set_definition(options_.degree.Name());
  e.set_sample_count(m.n);
  e.set_lambda_augment(lam.augment);
  e.set_lambda_loss(lam.loss);
  e.set_learner_iteration(k);
  e.set_regime(lam.partial_symmetry ? proto::C1_PARTIAL : proto::C2_NONE);
  e.set_epsilon(MeanOf(gaps_));
  e.set_delta(deltas_.empty() ? 0.0 : MeanOf(deltas_));
  e.set_bound(symmetry::Proposition1Bound(e.epsilon(), e.delta(), options_.gamma));
  e.set_horizon(static_cast<uint32_t>(options_.horizon));
  return e;
}

}  // namespace pse::quantifier
