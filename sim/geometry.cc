#include "sim/geometry.h"

#include <algorithm>
#include <numeric>

namespace pse::sim {

std::vector<int> ByDistance(const std::vector<Eigen::Vector2d>& others, const Eigen::Vector2d& p, int self) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(others.size()); ++i) {
    if (i != self) idx.push_back(i);
  }
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
    return (others[static_cast<size_t>(a)] - p).squaredNorm() < (others[static_cast<size_t>(b)] - p).squaredNorm();
  });
  return idx;
}

int PairsCloserThan(const std::vector<Eigen::Vector2d>& robots, double distance) {
  int n = 0;
  const double d2 = distance * distance;
  for (size_t i = 0; i < robots.size(); ++i)
    for (size_t j = i + 1; j < robots.size(); ++j) n += (robots[i] - robots[j]).squaredNorm() < d2 ? 1 : 0;
  return n;
}

}  // namespace pse::sim
