#include "learner/mappo/gae.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace pse::learner {

Eigen::VectorXf ComputeGae(const Eigen::VectorXf& rewards, const Eigen::VectorXf& values, const Eigen::VectorXf& dones,
                           const Eigen::VectorXf& next_values, int T, int E, int N, double gamma, double lambda) {
  if (rewards.size() != T * E * N || values.size() != T * E * N || dones.size() != T * E || next_values.size() != E * N) {
    throw Error("gae: arrays do not match a rollout of " + std::to_string(T) + "×" + std::to_string(E) + "×" +
                std::to_string(N));
  }
  Eigen::VectorXf adv(T * E * N);
  for (int e = 0; e < E; ++e) {
    for (int i = 0; i < N; ++i) {
      double running = 0;
      for (int t = T - 1; t >= 0; --t) {
        const int row = (t * E + e) * N + i;
        const double not_done = 1.0 - dones(t * E + e);
        const double next = t + 1 < T ? values(((t + 1) * E + e) * N + i) : next_values(e * N + i);
        const double delta = rewards(row) + gamma * next * not_done - values(row);
        running = delta + gamma * lambda * not_done * running;
        adv(row) = static_cast<float>(running);
      }
    }
  }
  return adv;
}

void ValueNormalizer::Update(const Eigen::VectorXf& x) {
  if (x.size() == 0) return;
  UpdateMoments(x.cast<double>().mean(), x.cast<double>().array().square().mean());
}

void ValueNormalizer::UpdateMoments(double mean, double mean_sq) {
  mean_ = beta_ * mean_ + (1 - beta_) * mean;
  mean_sq_ = beta_ * mean_sq_ + (1 - beta_) * mean_sq;
  debias_ = beta_ * debias_ + (1 - beta_);
}

double ValueNormalizer::mean() const { return debias_ > 0 ? mean_ / std::max(debias_, 1e-5) : 0.0; }

double ValueNormalizer::stddev() const {
  if (debias_ <= 0) return 1.0;
  const double m = mean(), sq = mean_sq_ / std::max(debias_, 1e-5);
  return std::sqrt(std::max(sq - m * m, 1e-2));
}

Eigen::VectorXf ValueNormalizer::Normalize(const Eigen::VectorXf& x) const {
  return ((x.array().cast<double>() - mean()) / stddev()).cast<float>();
}

Eigen::VectorXf ValueNormalizer::Denormalize(const Eigen::VectorXf& x) const {
  return (x.array().cast<double>() * stddev() + mean()).cast<float>();
}

void ValueNormalizer::SetState(const std::vector<double>& s) {
  if (s.size() != 3) throw Error("checkpoint: value normaliser state needs 3 values");
  mean_ = s[0];
  mean_sq_ = s[1];
  debias_ = s[2];
}

}  // namespace pse::learner
