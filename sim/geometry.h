// Small 2-D helpers shared by the tasks. Every result depends on distances
// only, so it is unchanged by rotations and permutations (what equivariant
// observations need).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "sim/world.h"

namespace pse::sim {

// xy positions of bodies first..first+count−1.
inline std::vector<Eigen::Vector2d> Positions(const World& world, int first, int count) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) out.push_back(world.Position2(first + i));
  return out;
}

// Indices of `others` (excluding `self` if ≥ 0) ordered by distance to `p`;
// ties keep index order.
std::vector<int> ByDistance(const std::vector<Eigen::Vector2d>& others, const Eigen::Vector2d& p, int self = -1);

// Number of robot pairs whose centres are closer than `distance`.
int PairsCloserThan(const std::vector<Eigen::Vector2d>& robots, double distance);

// Writes v at out[k], out[k+1] and advances k.
inline void Put2(const Eigen::Vector2d& v, float* out, int& k) {
  out[k++] = static_cast<float>(v.x());
  out[k++] = static_cast<float>(v.y());
}

}  // namespace pse::sim
