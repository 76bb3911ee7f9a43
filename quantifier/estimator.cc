#include "quantifier/estimator.h"

#include <cmath>
#include <random>
#include <sstream>

#include "core/error.h"
#include "sim/make_env.h"
#include "sim/transform_state.h"

namespace pse::quantifier {
namespace {

Eigen::VectorXd ToDouble(const Eigen::VectorXf& v) { return v.cast<double>(); }

}  // namespace

PairedRollout::PairedRollout(std::shared_ptr<const sim::Task> task, const sim::EnvOptions& options)
    : side_a_(task, options), side_b_(task, options) {}

PairOutcome PairedRollout::Evaluate(const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                                    const symmetry::GroupElement& g, uint64_t noise_seed_a, uint64_t noise_seed_b) {
  if (actions.empty()) throw Error("quantifier: a paired rollout needs at least one action");
  const sim::TaskSpec& spec = side_a_.spec();
  side_a_.Restore(state);
  side_b_.Restore(sim::TransformSimState(spec, g, state));
  side_a_.ReseedNoise(noise_seed_a);
  side_b_.ReseedNoise(noise_seed_b);
  PairOutcome out;
  for (size_t t = 0; t < actions.size(); ++t) {
    const sim::StepResult ra = side_a_.Step(actions[t]);
    const sim::StepResult rb = side_b_.Step(g.ApplyActions(spec.action, actions[t]));
    if (t == 0) {
      for (int i = 0; i < spec.num_agents; ++i) {
        const double gap = std::abs(double(ra.rewards(i)) - double(rb.rewards(g.permutation()[static_cast<size_t>(i)])));
        out.reward_gap = std::max(out.reward_gap, gap);
      }
    }
  }
  out.transformed_next = g.Apply(side_a_.dynamic_layout(), ToDouble(side_a_.DynamicState()));
  out.paired_next = ToDouble(side_b_.DynamicState());
  out.d = symmetry::SymmetryDegree(out.transformed_next, out.paired_next);
  return out;
}

double TransitionMmd(PairedRollout& pair, const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                     const symmetry::GroupElement& g, int draws, std::mt19937_64& rng) {
  if (draws < 2) throw Error("quantifier: δ needs at least 2 draws per side");
  Eigen::MatrixXd x, y;
  for (int k = 0; k < draws; ++k) {
    const PairOutcome draw = pair.Evaluate(state, actions, g, rng(), rng());
    if (k == 0) {
      x.resize(draws, draw.transformed_next.size());
      y.resize(draws, draw.paired_next.size());
    }
    x.row(k) = draw.transformed_next.transpose();
    y.row(k) = draw.paired_next.transpose();
  }
  const double sigma = std::sqrt(0.5 * (x.rowwise().squaredNorm().mean() + y.rowwise().squaredNorm().mean()));
  return std::sqrt(symmetry::GaussianMmd2(x, y, sigma > 0 ? sigma : 1.0));
}

QuantifyResult Quantify(const QuantifyOptions& options) {
  if (options.samples < 1 || options.horizon < 1) throw Error("quantify: samples and horizon must be ≥ 1");
  auto task = sim::MakeTask(options.task, options.env);
  sim::Env roller(task, options.env);
  PairedRollout pair(task, options.env);
  const sim::TaskSpec& spec = roller.spec();
  const auto rotations = symmetry::NonIdentityRotations(spec.num_agents);
  std::mt19937_64 rng(options.seed);

  std::vector<double> all, gaps, deltas;
  std::array<std::vector<double>, 3> per_rotation;
  const int last_start = std::max(0, roller.episode_length() - options.horizon - 1);
  for (int s = 0; s < options.samples; ++s) {
    // A reachable state: a random-policy prefix of a fresh episode.
    roller.Reset(options.seed * 100003u + static_cast<uint64_t>(s));
    const int prefix = std::uniform_int_distribution<int>(0, last_start)(rng);
    for (int t = 0; t < prefix; ++t) roller.Step(roller.RandomActions(rng));
    const proto::SimStateData state = roller.Save();
    std::vector<Eigen::MatrixXf> actions;
    for (int h = 0; h < options.horizon; ++h) actions.push_back(roller.RandomActions(rng));

    for (size_t r = 0; r < rotations.size(); ++r) {
      const uint64_t seed_a = rng(), seed_b = rng();
      const PairOutcome o = pair.Evaluate(state, actions, rotations[r], seed_a, seed_b);
      all.push_back(o.d);
      per_rotation[r].push_back(o.d);
      gaps.push_back(o.reward_gap);
      if (options.mmd_draws >= 2 && options.env.level > 0) {
        deltas.push_back(TransitionMmd(pair, state, actions, rotations[r], options.mmd_draws, rng));
      }
    }
  }
  QuantifyResult result;
  result.d = symmetry::Summarize(all);
  for (size_t r = 0; r < 3; ++r) result.per_rotation[r] = symmetry::Summarize(per_rotation[r]);
  result.epsilon = symmetry::Summarize(gaps).mean;
  result.delta = deltas.empty() ? 0.0 : symmetry::Summarize(deltas).mean;
  result.bound = symmetry::Proposition1Bound(result.epsilon, result.delta, options.gamma);
  return result;
}

std::string QuantifyResult::Json(const std::string& task, double level) const {
  std::ostringstream out;
  out.precision(6);
  out << "{\"task\": \"" << task << "\", \"level\": " << level << ", \"samples\": " << per_rotation[0].n
      << ", \"D_mean\": " << d.mean << ", \"D_std\": " << d.std << ", \"D_per_rotation\": [" << per_rotation[0].mean
      << ", " << per_rotation[1].mean << ", " << per_rotation[2].mean << "], \"epsilon\": " << epsilon
      << ", \"delta\": " << delta << ", \"bound\": " << bound << "}";
  return out.str();
}

}  // namespace pse::quantifier
