// The symmetry-degree estimator (paper Eq. 3) over paired transformed
// rollouts, as a library: `pse quantify` calls it on random-policy states; the
// quantifier service calls PairedRollout on states from the trajectory stream.
//
// For a state s and actions a_1..a_H: side A restores s and steps a_1..a_H to
// s'; side B restores g·s and steps g·a_1..g·a_H to s̄'. The paper's Eq. 3,
// D_eq3 = 1 − ½‖g·s' − s̄'‖² / (‖g·s'‖² + ‖s̄'‖²) on the dynamic state, with
// independent noise on the two sides, is always reported. The D that sets λ
// is by default Eq. 3 on the state *changes* g·(s' − s) and s̄' − g·s with the
// twin given side A's noise draws carried through g: positions that a step
// hardly moves no longer swamp the comparison, and zero-mean noise (a world
// symmetric in distribution) no longer reads as asymmetry, while a biased
// noise still does (docs/method.md, "Symmetry degree D").
// Thread-compatible: one thread per PairedRollout.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "nn/eigen_policy.h"
#include "proto/config.pb.h"
#include "proto/sim_state.pb.h"
#include "sim/env.h"
#include "symmetry/degree.h"
#include "symmetry/estimate_check.h"
#include "symmetry/group.h"

namespace pse::rollout {

using Quantity = proto::SymmetryConfig::Estimator;
using TwinNoise = proto::SymmetryConfig::TwinNoise;

// What a symmetry degree compares (SymmetryConfig.estimator, .twin_noise).
struct DegreeDefinition {
  Quantity quantity = proto::SymmetryConfig::STATE_CHANGE;
  TwinNoise noise = proto::SymmetryConfig::SHARED;

  static DegreeDefinition Eq3() { return {proto::SymmetryConfig::NEXT_STATE, proto::SymmetryConfig::INDEPENDENT}; }
  static DegreeDefinition FromConfig(const proto::SymmetryConfig& c) { return {c.estimator(), c.twin_noise()}; }
  std::string Name() const;  // "state_change/shared".
};

// One evaluated pair.
struct PairOutcome {
  double d_next = 1;        // Eq. 3 on the states after H steps.
  double d_change = 1;      // Eq. 3 on the state changes over the H steps.
  double reward_gap = 0;    // max_i |r_i(s, a) − r̄_σ(i)(g·s, g·a)| over the first step.
  Eigen::VectorXd transformed_next;  // g·s'.
  Eigen::VectorXd paired_next;       // s̄'.

  double Degree(Quantity q) const { return q == proto::SymmetryConfig::NEXT_STATE ? d_next : d_change; }
};

class PairedRollout {
 public:
  PairedRollout(std::shared_ptr<const sim::Task> task, const sim::EnvOptions& options);

  // Throws pse::Error if the state or the actions do not fit the task. With
  // SHARED noise side B replays side A's draws (noise_seed_b is unused).
  PairOutcome Evaluate(const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                       const symmetry::GroupElement& g, TwinNoise noise, uint64_t noise_seed_a, uint64_t noise_seed_b);

  // D of `definition` for one pair, and D_eq3 beside it, from the same side-A
  // noise (one rollout pair for an INDEPENDENT definition, two for SHARED).
  struct Degrees {
    double d = 1;
    double d_eq3 = 1;
    double reward_gap = 0;
  };
  Degrees Measure(const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                  const symmetry::GroupElement& g, const DegreeDefinition& definition, std::mt19937_64& rng);

  const sim::TaskSpec& spec() const { return side_a_.spec(); }

 private:
  sim::Env side_a_;
  sim::Env side_b_;
};

// δ for one (s, a, g): the MMD between `draws` samples of g·s' and of s̄',
// fresh independent noise per draw, Gaussian kernel with the RMS state norm as bandwidth
// (so δ measures differences relative to the state's own scale; a median
// heuristic would make it scale-free). Needs draws ≥ 2.
double TransitionMmd(PairedRollout& pair, const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                     const symmetry::GroupElement& g, int draws, std::mt19937_64& rng);

struct QuantifyOptions {
  proto::Task task = proto::FORMATION_CHANGE;
  sim::EnvOptions env;
  int samples = 200;     // States drawn from rollouts of `policy` (random actions if null).
  int horizon = 1;       // H: steps of each paired rollout (H = 1 is Eq. 3 literally).
  DegreeDefinition degree;  // What D compares; every definition is reported too.
  bool dihedral = false;    // Also the four reflections (symmetry.group D4).
  uint64_t seed = 1;
  int mmd_draws = 4;     // Next-state draws per side for δ (0 skips δ).
  double gamma = 0.99;   // For the Proposition-1 bound.
  // Draw the states and the H actions from this policy's own (sampled)
  // rollouts instead of uniformly random ones: D where a trained policy goes.
  // Not owned; must fit the task.
  const nn::Policy* policy = nullptr;
};

// Task, environment, horizon, seed, degree definition and γ of a config.
// What the config's quantifier stamps on its estimates: horizon, definition, elements.
symmetry::ExpectedEstimate ExpectedEstimateFromConfig(const proto::ExperimentConfig& config);

QuantifyOptions QuantifyOptionsFromConfig(const proto::ExperimentConfig& config);

struct QuantifyResult {
  DegreeDefinition definition;
  symmetry::MeanStd d;                      // D of `definition`, over all samples and elements.
  std::vector<symmetry::MeanStd> per_element;  // The same per element, NonIdentityElements order
  std::vector<std::string> element_labels;     // (rot90, rot180, rot270[, flip, flip_rot90, …]).
  // Every definition: [quantity][twin noise]; [NEXT_STATE][INDEPENDENT] is D_eq3.
  std::array<std::array<symmetry::MeanStd, 2>, 2> by_definition;
  const symmetry::MeanStd& d_eq3() const {
    return by_definition[proto::SymmetryConfig::NEXT_STATE][proto::SymmetryConfig::INDEPENDENT];
  }
  double epsilon = 0;  // Mean reward asymmetry.
  double delta = 0;    // Mean MMD between g·s' and s̄' samples.
  double bound = 0;    // Proposition 1.
  std::vector<int> sample_steps;  // The episode step each sample's state was taken at.
  std::string Json(const std::string& task, double level) const;
};

// Draws `samples` states from random-policy (or `policy`) episodes, each at a
// step drawn uniformly among those that leave H actions before the time limit
// (an episode that ends before its drawn step is drawn again), and evaluates
// every non-identity element (rotations, and reflections if dihedral) on each.
QuantifyResult Quantify(const QuantifyOptions& options);

}  // namespace pse::rollout
