#include "rollout/sim_state_draw.h"

namespace pse::rollout {
namespace {

// SplitMix64's finalizer: every input bit moves every output bit.
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

uint64_t Draw(uint64_t seed, int env, uint64_t episode, int step) {
  uint64_t h = Mix(seed ^ 0x51e57a7e5a3b1e00ull);  // Apart from the streams seeded with `seed` itself.
  h = Mix(h ^ static_cast<uint64_t>(env));
  h = Mix(h ^ episode);
  return Mix(h ^ static_cast<uint64_t>(step));
}

}  // namespace

int DrawSimStateStep(uint64_t seed, int env, uint64_t episode, int episode_step, int steps, int horizon) {
  const int choices = steps - horizon + 1;
  if (choices <= 1) return 0;
  return static_cast<int>(Draw(seed, env, episode, episode_step) % static_cast<uint64_t>(choices));
}

bool KeepSimStateAt(uint64_t seed, int env, uint64_t episode, int step) {
  if (step <= 0) return true;
  return Draw(seed, env, episode, step) % (static_cast<uint64_t>(step) + 1) == 0;
}

}  // namespace pse::rollout
