#include "rollout/symmetry_estimator.h"

#include <cmath>
#include <random>
#include <sstream>

#include "core/error.h"
#include "rollout/policy_eval.h"
#include "sim/make_env.h"
#include "sim/transform_state.h"

namespace pse::rollout {
namespace {

constexpr int kPrefixAttempts = 100;  // Episodes drawn for one sample before giving up (a task that always ends at once).

Eigen::VectorXd ToDouble(const Eigen::VectorXf& v) { return v.cast<double>(); }

}  // namespace

PairedRollout::PairedRollout(std::shared_ptr<const sim::Task> task, const sim::EnvOptions& options)
    : side_a_(task, options), side_b_(task, options) {}

std::string DegreeDefinition::Name() const {
  return std::string(quantity == proto::SymmetryConfig::NEXT_STATE ? "next_state" : "state_change") + "/" +
         (noise == proto::SymmetryConfig::SHARED ? "shared" : "independent");
}

PairOutcome PairedRollout::Evaluate(const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                                    const symmetry::GroupElement& g, TwinNoise noise, uint64_t noise_seed_a,
                                    uint64_t noise_seed_b) {
  if (actions.empty()) throw Error("quantifier: a paired rollout needs at least one action");
  const sim::TaskSpec& spec = side_a_.spec();
  const bool shared = noise == proto::SymmetryConfig::SHARED;
  side_a_.RestoreReseeded(state, noise_seed_a);
  side_b_.RestoreReseeded(sim::TransformSimState(spec, g, state), shared ? noise_seed_a : noise_seed_b);
  // Side B borrows g only for this call, whatever Step throws.
  struct Carry {
    sim::Env& env;
    ~Carry() { env.CarryNoiseThrough(nullptr); }
  } carry{side_b_};
  side_b_.CarryNoiseThrough(shared ? &g : nullptr);
  const symmetry::Layout& layout = side_a_.dynamic_layout();
  const Eigen::VectorXd transformed_start = g.Apply(layout, ToDouble(side_a_.DynamicState()));
  const Eigen::VectorXd paired_start = ToDouble(side_b_.DynamicState());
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
  out.transformed_next = g.Apply(layout, ToDouble(side_a_.DynamicState()));
  out.paired_next = ToDouble(side_b_.DynamicState());
  out.d_next = symmetry::SymmetryDegree(out.transformed_next, out.paired_next);
  out.d_change = symmetry::SymmetryDegree(out.transformed_next - transformed_start, out.paired_next - paired_start);
  return out;
}

PairedRollout::Degrees PairedRollout::Measure(const proto::SimStateData& state,
                                              const std::vector<Eigen::MatrixXf>& actions,
                                              const symmetry::GroupElement& g, const DegreeDefinition& definition,
                                              std::mt19937_64& rng) {
  const uint64_t seed_a = rng(), seed_b = rng();
  const PairOutcome eq3 = Evaluate(state, actions, g, proto::SymmetryConfig::INDEPENDENT, seed_a, seed_b);
  Degrees out{eq3.d_next, eq3.d_next, eq3.reward_gap};
  if (definition.noise == proto::SymmetryConfig::INDEPENDENT) {
    out.d = eq3.Degree(definition.quantity);
  } else {
    out.d = Evaluate(state, actions, g, definition.noise, seed_a, seed_b).Degree(definition.quantity);
  }
  return out;
}

double TransitionMmd(PairedRollout& pair, const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                     const symmetry::GroupElement& g, int draws, std::mt19937_64& rng) {
  if (draws < 2) throw Error("quantifier: δ needs at least 2 draws per side");
  Eigen::MatrixXd x, y;
  for (int k = 0; k < draws; ++k) {
    const PairOutcome draw = pair.Evaluate(state, actions, g, proto::SymmetryConfig::INDEPENDENT, rng(), rng());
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

symmetry::ExpectedEstimate ExpectedEstimateFromConfig(const proto::ExperimentConfig& config) {
  const QuantifyOptions o = QuantifyOptionsFromConfig(config);
  const int agents = sim::MakeTask(o.task, o.env)->spec().num_agents;
  return {static_cast<uint32_t>(o.horizon), o.degree.Name(), symmetry::NonIdentityElements(o.dihedral, agents)};
}

QuantifyOptions QuantifyOptionsFromConfig(const proto::ExperimentConfig& config) {
  QuantifyOptions o;
  o.task = config.task();
  o.env = sim::EnvOptionsFromConfig(config);
  o.horizon = static_cast<int>(config.symmetry().horizon());
  o.degree = DegreeDefinition::FromConfig(config.symmetry());
  o.dihedral = config.symmetry().group() == proto::SymmetryConfig::D4;
  o.seed = config.seed();
  // The discount the learner trains with: Proposition 1 bounds its value gap.
  o.gamma = config.algorithm() == proto::MAPPO ? config.mappo().gamma() : config.off_policy().gamma();
  return o;
}

QuantifyResult Quantify(const QuantifyOptions& options) {
  if (options.samples < 1 || options.horizon < 1) throw Error("quantify: samples and horizon must be ≥ 1");
  auto task = sim::MakeTask(options.task, options.env);
  sim::Env roller(task, options.env);
  PairedRollout pair(task, options.env);
  const sim::TaskSpec& spec = roller.spec();
  const auto elements = symmetry::NonIdentityElements(options.dihedral, spec.num_agents);
  std::mt19937_64 rng(options.seed);
  const DegreeDefinition& chosen = options.degree;

  std::vector<double> gaps, deltas;
  std::vector<int> sample_steps;
  std::array<std::array<std::vector<double>, 2>, 2> by_definition;
  std::vector<std::vector<double>> per_element(elements.size());
  // A state at step t leaves the H actions t … t + H − 1 inside the episode's time limit.
  const int last_start = std::max(0, roller.episode_length() - options.horizon);
  if (options.policy != nullptr) rollout::CheckPolicyFitsTask(options.policy->spec(), spec);
  Eigen::MatrixXf obs;
  const auto act = [&](const sim::Env& env) -> Eigen::MatrixXf {
    if (options.policy == nullptr) return env.RandomActions(rng);
    env.Observe(&obs);
    return options.policy->Act(obs, rng).actions;
  };
  for (int s = 0; s < options.samples; ++s) {
    // A reachable state: a prefix of a fresh episode, then the H actions the
    // same behaviour takes from there (side A replays them from the state).
    // An episode that ends inside the prefix (a task end, as wildlife's traps)
    // is drawn again, prefix and all: stepping on past its end would reach
    // states no episode visits, and redrawing keeps every step of every
    // episode equally likely.
    bool reached = false;
    for (int attempt = 0; attempt < kPrefixAttempts && !reached; ++attempt) {
      roller.Reset(options.seed * 100003u + static_cast<uint64_t>(s) + static_cast<uint64_t>(attempt) * 1000003u);
      const int prefix = std::uniform_int_distribution<int>(0, last_start)(rng);
      reached = true;
      for (int t = 0; t < prefix && reached; ++t) reached = !roller.Step(act(roller)).done;
    }
    if (!reached) {
      throw Error("quantify: " + std::to_string(kPrefixAttempts) + " episodes in a row ended before the drawn step");
    }
    sample_steps.push_back(roller.episode_step());
    const proto::SimStateData state = roller.Save(sim::Env::RandomStream::kOmit);  // The pair reseeds it.
    std::vector<Eigen::MatrixXf> actions;
    for (int h = 0; h < options.horizon; ++h) {
      actions.push_back(act(roller));
      // The policy's next action needs the state after this one; after an episode's end there is none.
      if (options.policy != nullptr && roller.Step(actions.back()).done) break;
    }

    for (size_t r = 0; r < elements.size(); ++r) {
      const uint64_t seed_a = rng(), seed_b = rng();
      // Both twin-noise pairings from the same side-A draws, each read both ways.
      for (TwinNoise noise : {proto::SymmetryConfig::INDEPENDENT, proto::SymmetryConfig::SHARED}) {
        const PairOutcome o = pair.Evaluate(state, actions, elements[r], noise, seed_a, seed_b);
        for (Quantity q : {proto::SymmetryConfig::NEXT_STATE, proto::SymmetryConfig::STATE_CHANGE}) {
          by_definition[q][noise].push_back(o.Degree(q));
          if (q == chosen.quantity && noise == chosen.noise) per_element[r].push_back(o.Degree(q));
        }
        if (noise == proto::SymmetryConfig::INDEPENDENT) gaps.push_back(o.reward_gap);
      }
      if (options.mmd_draws >= 2 && options.env.level > 0) {
        deltas.push_back(TransitionMmd(pair, state, actions, elements[r], options.mmd_draws, rng));
      }
    }
  }
  QuantifyResult result;
  result.definition = chosen;
  for (int q = 0; q < 2; ++q)
    for (int n = 0; n < 2; ++n) result.by_definition[q][n] = symmetry::Summarize(by_definition[q][n]);
  result.d = result.by_definition[chosen.quantity][chosen.noise];
  for (size_t r = 0; r < elements.size(); ++r) {
    result.per_element.push_back(symmetry::Summarize(per_element[r]));
    result.element_labels.push_back(elements[r].Label());
  }
  result.epsilon = symmetry::Summarize(gaps).mean;
  result.delta = deltas.empty() ? 0.0 : symmetry::Summarize(deltas).mean;
  result.bound = symmetry::Proposition1Bound(result.epsilon, result.delta, options.gamma);
  result.sample_steps = std::move(sample_steps);
  return result;
}

std::string QuantifyResult::Json(const std::string& task, double level) const {
  std::ostringstream out;
  out.precision(6);
  out << "{\"task\": \"" << task << "\", \"level\": " << level << ", \"samples\": " << per_element[0].n
      << ", \"definition\": \"" << definition.Name() << "\", \"D_mean\": " << d.mean << ", \"D_std\": " << d.std
      << ", \"D_per_rotation\": [" << per_element[0].mean << ", " << per_element[1].mean << ", "
      << per_element[2].mean << "], \"D_per_element\": {";
  for (size_t r = 0; r < per_element.size(); ++r) {
    out << (r ? ", " : "") << "\"" << element_labels[r] << "\": " << per_element[r].mean;
  }
  out << "}, \"D_eq3\": " << d_eq3().mean << ", \"D_by_definition\": {";
  const char* sep = "";
  for (Quantity q : {proto::SymmetryConfig::NEXT_STATE, proto::SymmetryConfig::STATE_CHANGE}) {
    for (TwinNoise n : {proto::SymmetryConfig::INDEPENDENT, proto::SymmetryConfig::SHARED}) {
      out << sep << "\"" << DegreeDefinition{q, n}.Name() << "\": " << by_definition[q][n].mean;
      sep = ", ";
    }
  }
  out << "}, \"epsilon\": " << epsilon << ", \"delta\": " << delta << ", \"bound\": ";
  if (std::isfinite(bound)) {
    out << bound;
  } else {
    out << "null";  // γ = 1: JSON has no infinity.
  }
  out << "}";
  return out.str();
}

}  // namespace pse::rollout
