// Seeded 2-D Perlin gradient noise, for the formation-change terrain.
// Deterministic for a seed; thread-compatible (const methods are thread-safe).
#pragma once

#include <array>
#include <cstdint>

namespace pse::sim {

class Perlin2D {
 public:
  explicit Perlin2D(uint64_t seed);
  // Noise at (x, y), in about [−1, 1]; lattice spacing 1.
  double At(double x, double y) const;

 private:
  std::array<int, 512> perm_{};
};

}  // namespace pse::sim
