#include "sim/arena.h"

namespace pse::sim {

void AddSquareWalls(World& world, double at) {
  const Eigen::Vector2d normals[4] = {{-1, 0}, {0, -1}, {1, 0}, {0, 1}};  // Pointing into the arena.
  for (const auto& n : normals) world.AddWall(n, at);
}

}  // namespace pse::sim
