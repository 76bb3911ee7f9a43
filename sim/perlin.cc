#include "sim/perlin.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace pse::sim {
namespace {

double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
double Lerp(double a, double b, double t) { return a + t * (b - a); }
double Grad(int hash, double x, double y) {
  switch (hash & 7) {  // Eight gradient directions.
    case 0: return x + y;
    case 1: return x - y;
    case 2: return -x + y;
    case 3: return -x - y;
    case 4: return x;
    case 5: return -x;
    case 6: return y;
    default: return -y;
  }
}

}  // namespace

Perlin2D::Perlin2D(uint64_t seed) {
  std::array<int, 256> p{};
  std::iota(p.begin(), p.end(), 0);
  std::mt19937_64 rng(seed);
  for (int i = 255; i > 0; --i) {  // Fisher–Yates with our own draws: portable across libstdc++ versions.
    const int j = static_cast<int>(rng() % static_cast<uint64_t>(i + 1));
    std::swap(p[static_cast<size_t>(i)], p[static_cast<size_t>(j)]);
  }
  for (size_t i = 0; i < 512; ++i) perm_[i] = p[i & 255];
}

double Perlin2D::At(double x, double y) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const int xi = static_cast<int>(fx) & 255, yi = static_cast<int>(fy) & 255;
  const double dx = x - fx, dy = y - fy;
  const double u = Fade(dx), v = Fade(dy);
  const int aa = perm_[static_cast<size_t>(perm_[static_cast<size_t>(xi)] + yi)];
  const int ab = perm_[static_cast<size_t>(perm_[static_cast<size_t>(xi)] + yi + 1)];
  const int ba = perm_[static_cast<size_t>(perm_[static_cast<size_t>(xi + 1)] + yi)];
  const int bb = perm_[static_cast<size_t>(perm_[static_cast<size_t>(xi + 1)] + yi + 1)];
  return Lerp(Lerp(Grad(aa, dx, dy), Grad(ba, dx - 1, dy), u),
              Lerp(Grad(ab, dx, dy - 1), Grad(bb, dx - 1, dy - 1), u), v);
}

}  // namespace pse::sim
