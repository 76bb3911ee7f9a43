#include "symmetry/copy_novelty.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"

namespace pse::symmetry {
namespace {

// The spread's pairs: a fixed stream, so one batch always reads the same.
constexpr uint64_t kSpreadSeed = 0x5eed5bead;

// Distance from `x` to its nearest row of `rows`, and that row's index.
double NearestDistance(const Eigen::MatrixXf& rows, const Eigen::Ref<const Eigen::RowVectorXf>& x,
                       Eigen::Index* nearest = nullptr) {
  Eigen::Index row = 0;
  const float d2 = (rows.rowwise() - x).rowwise().squaredNorm().minCoeff(&row);
  if (nearest != nullptr) *nearest = row;
  return std::sqrt(static_cast<double>(d2));
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void CheckRows(const Eigen::MatrixXf& m, const Layout& layout, int agents, const char* what) {
  if (m.rows() == 0 || m.rows() % agents != 0 || m.cols() != layout.size()) {
    throw Error(std::string("copy novelty: ") + what + " must be (states · " + std::to_string(agents) + ") × " +
                std::to_string(layout.size()) + ", got " + std::to_string(m.rows()) + " × " + std::to_string(m.cols()));
  }
}

}  // namespace

CopyNovelty MeasureCopyNovelty(const Layout& row_layout, int agents, const Eigen::MatrixXf& batch,
                               const Eigen::MatrixXf& fresh, const GroupElement& g, int stride) {
  if (agents < 1 || g.agents() != agents) throw Error("copy novelty: the element's agents must be the batch's");
  if (stride < 1) throw Error("copy novelty: stride must be ≥ 1");
  CheckRows(batch, row_layout, agents, "batch");
  CheckRows(fresh, row_layout, agents, "fresh");
  std::vector<double> copy_d, fresh_d;
  int same_state = 0;
  for (Eigen::Index s = 0; s < batch.rows() / agents; s += stride) {
    const Eigen::MatrixXf copy = g.ApplyRows(row_layout, batch.middleRows(s * agents, agents));
    for (int i = 0; i < agents; ++i) {
      Eigen::Index nearest = 0;
      copy_d.push_back(NearestDistance(batch, copy.row(i), &nearest));
      same_state += nearest / agents == s ? 1 : 0;
    }
  }
  std::vector<double> pair_d;
  std::mt19937_64 rng(kSpreadSeed);
  std::uniform_int_distribution<Eigen::Index> any_row(0, batch.rows() - 1);
  for (Eigen::Index s = 0; s < fresh.rows() / agents; s += stride) {
    for (int i = 0; i < agents; ++i) {
      const Eigen::Index r = s * agents + i;
      fresh_d.push_back(NearestDistance(batch, fresh.row(r)));
      pair_d.push_back(static_cast<double>((fresh.row(r) - batch.row(any_row(rng))).norm()));
    }
  }
  CopyNovelty out;
  out.copies = static_cast<int>(copy_d.size());
  out.fresh = static_cast<int>(fresh_d.size());
  out.same_state_share = static_cast<double>(same_state) / std::max(1, out.copies);
  out.copy_distance = Median(std::move(copy_d));
  out.fresh_distance = Median(std::move(fresh_d));
  out.spread = Median(std::move(pair_d));
  return out;
}

}  // namespace pse::symmetry
