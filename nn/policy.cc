#include "nn/policy.h"

#include <cmath>

namespace pse::nn {

ActResult Policy::Act(const Eigen::Ref<const Eigen::MatrixXf>& obs, std::mt19937_64& rng, bool deterministic) const {
  const Eigen::MatrixXf out = Forward(obs);
  ActResult r;
  r.log_probs.resize(out.rows());
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (spec().discrete_actions()) {
    r.actions.resize(out.rows(), 1);
    for (Eigen::Index i = 0; i < out.rows(); ++i) {
      const float m = out.row(i).maxCoeff();
      const Eigen::RowVectorXd p = (out.row(i).array() - m).exp().cast<double>();
      const double z = p.sum();
      int a = 0;
      if (deterministic) {
        out.row(i).maxCoeff(&a);
      } else {
        double u = uniform(rng) * z;
        for (a = 0; a + 1 < p.size() && u >= p(a); ++a) u -= p(a);
      }
      r.actions(i, 0) = static_cast<float>(a);
      r.log_probs(i) = static_cast<float>(std::log(p(a) / z));
    }
  } else {
    const Eigen::RowVectorXf sigma = log_std();
    r.actions.resize(out.rows(), out.cols());
    std::normal_distribution<double> normal(0.0, 1.0);
    for (Eigen::Index i = 0; i < out.rows(); ++i) {
      double lp = 0;
      for (Eigen::Index j = 0; j < out.cols(); ++j) {
        const double sd = std::exp(double(sigma(j)));
        const double eps = deterministic ? 0.0 : normal(rng);
        r.actions(i, j) = static_cast<float>(out(i, j) + sd * eps);
        lp += -0.5 * eps * eps - std::log(sd) - 0.5 * std::log(2 * M_PI);
      }
      r.log_probs(i) = static_cast<float>(lp);
    }
  }
  return r;
}

}  // namespace pse::nn
