// The symmetry degree D (paper Eq. 3) and the sample statistics the
// quantifier reports with it. Pure functions; thread-safe.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace pse::symmetry {

// D = 1 − ½·‖a − b‖² / (‖a‖² + ‖b‖²) for a = g·s' and b = s̄', in [0, 1].
// Two zero vectors are perfectly symmetric (D = 1).
double SymmetryDegree(const Eigen::Ref<const Eigen::VectorXd>& transformed_next,
                      const Eigen::Ref<const Eigen::VectorXd>& next_from_transformed);

// Unbiased estimate of MMD² between two samples with a Gaussian kernel of
// bandwidth `sigma` (rows are samples); clamped at 0. Needs ≥ 2 rows each.
double GaussianMmd2(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y,
                    double sigma);

// The median pairwise distance among the rows of x and y together (the usual
// bandwidth heuristic); 1 if all rows coincide.
double MedianPairwiseDistance(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y);

// Proposition 1: ε/(1−γ) + γ·δ/(1−γ); with γ = 1 +∞, or 0 where ε = δ = 0.
double Proposition1Bound(double epsilon, double delta, double gamma);

struct MeanStd {
  double mean = 0;
  double std = 0;  // Population standard deviation.
  size_t n = 0;
};
MeanStd Summarize(const std::vector<double>& values);

}  // namespace pse::symmetry
