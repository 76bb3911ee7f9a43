// Generalised advantage estimation and the running value normaliser of the
// reference MAPPO. Plain Eigen; thread-compatible.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace pse::learner {

// GAE(λ) over one rollout laid out (t, env, agent) as RolloutBatch.
//   values:      T·E·N critic values V(s_t) (denormalised)
//   next_values: E·N values of the states after the last step
// An episode that ended after step t (dones(t·E + e) = 1) is not bootstrapped.
// Returns advantages; returns = advantages + values.
Eigen::VectorXf ComputeGae(const Eigen::VectorXf& rewards, const Eigen::VectorXf& values,
                           const Eigen::VectorXf& dones, const Eigen::VectorXf& next_values, int steps, int envs,
                           int agents, double gamma, double lambda);

// Running mean and variance of value targets with exponential forgetting and
// debiasing (the reference's ValueNorm, β = 0.99999).
class ValueNormalizer {
 public:
  explicit ValueNormalizer(double beta = 0.99999) : beta_(beta) {}

  void Update(const Eigen::VectorXf& targets);
  // The same from a batch's mean and mean of squares (data-parallel learners
  // pool them over ranks first).
  void UpdateMoments(double mean, double mean_sq);
  double mean() const;
  double stddev() const;
  Eigen::VectorXf Normalize(const Eigen::VectorXf& x) const;
  Eigen::VectorXf Denormalize(const Eigen::VectorXf& x) const;

  // For checkpoints: {running mean, running mean of squares, debiasing term}.
  std::vector<double> State() const { return {mean_, mean_sq_, debias_}; }
  void SetState(const std::vector<double>& s);

 private:
  double beta_;
  double mean_ = 0, mean_sq_ = 0, debias_ = 0;
};

}  // namespace pse::learner
