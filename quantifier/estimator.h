// The symmetry-degree estimator (paper Eq. 3) over paired transformed
// rollouts, as a library: `pse quantify` calls it on random-policy states; the
// quantifier service calls PairedRollout on states from the trajectory stream.
//
// For a state s and actions a_1..a_H: side A restores s and steps a_1..a_H to
// s'; side B restores g·s and steps g·a_1..g·a_H to s̄'; D = 1 − ½‖g·s' − s̄'‖² /
// (‖g·s'‖² + ‖s̄'‖²) on the global state. The two sides draw independent noise.
// Thread-compatible: one thread per PairedRollout.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "proto/sim_state.pb.h"
#include "sim/env.h"
#include "symmetry/degree.h"
#include "symmetry/group.h"

namespace pse::quantifier {

// One evaluated pair.
struct PairOutcome {
  double d = 1;             // Eq. 3 on the states after H steps.
  double reward_gap = 0;    // max_i |r_i(s, a) − r̄_σ(i)(g·s, g·a)| over the first step.
  Eigen::VectorXd transformed_next;  // g·s'.
  Eigen::VectorXd paired_next;       // s̄'.
};

class PairedRollout {
 public:
  PairedRollout(std::shared_ptr<const sim::Task> task, const sim::EnvOptions& options);

  // Throws pse::Error if the state or the actions do not fit the task.
  PairOutcome Evaluate(const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                       const symmetry::GroupElement& g, uint64_t noise_seed_a, uint64_t noise_seed_b);

  const sim::TaskSpec& spec() const { return side_a_.spec(); }

 private:
  sim::Env side_a_;
  sim::Env side_b_;
};

// δ for one (s, a, g): the MMD between `draws` samples of g·s' and of s̄',
// fresh noise per draw, Gaussian kernel with the RMS state norm as bandwidth
// (so δ measures differences relative to the state's own scale; a median
// heuristic would make it scale-free). Needs draws ≥ 2.
double TransitionMmd(PairedRollout& pair, const proto::SimStateData& state, const std::vector<Eigen::MatrixXf>& actions,
                     const symmetry::GroupElement& g, int draws, std::mt19937_64& rng);

struct QuantifyOptions {
  proto::Task task = proto::NAVIGATION;
  sim::EnvOptions env;
  int samples = 200;     // States drawn from random-policy rollouts.
  int horizon = 1;       // H: steps of each paired rollout (H = 1 is Eq. 3 literally).
  uint64_t seed = 1;
  int mmd_draws = 4;     // Next-state draws per side for δ (0 skips δ).
  double gamma = 0.99;   // For the Proposition-1 bound.
};

struct QuantifyResult {
  symmetry::MeanStd d;                          // Over all samples and rotations.
  std::array<symmetry::MeanStd, 3> per_rotation;  // 90°, 180°, 270°.
  double epsilon = 0;  // Mean reward asymmetry.
  double delta = 0;    // Mean MMD between g·s' and s̄' samples.
  double bound = 0;    // Proposition 1.
  std::string Json(const std::string& task, double level) const;
};

// Draws `samples` states from random-policy episodes and evaluates every
// non-identity rotation on each.
QuantifyResult Quantify(const QuantifyOptions& options);

}  // namespace pse::quantifier
