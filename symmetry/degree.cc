#include "symmetry/degree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace pse::symmetry {

double SymmetryDegree(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b) {
  if (a.size() != b.size()) throw Error("symmetry: D of vectors of different sizes");
  const double norms = a.squaredNorm() + b.squaredNorm();
  if (norms == 0.0) return 1.0;
  return 1.0 - 0.5 * (a - b).squaredNorm() / norms;
}

double GaussianMmd2(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y,
                    double sigma) {
  const Eigen::Index m = x.rows(), n = y.rows();
  if (m < 2 || n < 2 || x.cols() != y.cols()) throw Error("symmetry: MMD needs two samples of ≥ 2 rows, same width");
  const double scale = -1.0 / (2.0 * sigma * sigma);
  auto k = [scale](const Eigen::VectorXd& u, const Eigen::VectorXd& v) { return std::exp(scale * (u - v).squaredNorm()); };
  double xx = 0, yy = 0, xy = 0;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      if (i != j) xx += k(x.row(i), x.row(j));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (i != j) yy += k(y.row(i), y.row(j));
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < n; ++j) xy += k(x.row(i), y.row(j));
  const double mmd2 = xx / double(m * (m - 1)) + yy / double(n * (n - 1)) - 2.0 * xy / double(m * n);
  return std::max(0.0, mmd2);
}

double MedianPairwiseDistance(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y) {
  Eigen::MatrixXd all(x.rows() + y.rows(), x.cols());
  all << x, y;
  std::vector<double> d;
  for (Eigen::Index i = 0; i < all.rows(); ++i)
    for (Eigen::Index j = i + 1; j < all.rows(); ++j) d.push_back((all.row(i) - all.row(j)).norm());
  if (d.empty()) return 1.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double median = d[d.size() / 2];
  return median > 0 ? median : 1.0;
}

double Proposition1Bound(double epsilon, double delta, double gamma) {
  if (gamma < 1.0) return epsilon / (1.0 - gamma) + gamma * delta / (1.0 - gamma);
  // γ = 1 (validate allows it): no discounting, so any gap grows without bound; 0/0 would be NaN.
  const double gaps = epsilon + gamma * delta;
  return gaps == 0 ? 0.0 : gaps > 0 ? std::numeric_limits<double>::infinity() : gaps;
}

MeanStd Summarize(const std::vector<double>& values) {
  MeanStd out;
  out.n = values.size();
  if (values.empty()) return out;
  double sum = 0;
  for (double v : values) sum += v;
  out.mean = sum / double(values.size());
  double sq = 0;
  for (double v : values) sq += (v - out.mean) * (v - out.mean);
  out.std = std::sqrt(sq / double(values.size()));
  return out;
}

}  // namespace pse::symmetry
