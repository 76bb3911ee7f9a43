// Where a rollout saves an environment's simulator state for the quantifier's
// paired rollouts: at a step drawn uniformly, so the states D is measured on
// follow the policy through its episodes rather than only their resets (with
// rollouts as long as an episode, every start state is a reset). Draws are a
// hash of (seed, environment, episode, step in the episode), all of which a
// checkpoint keeps: a resumed run draws the same, and no other random stream
// moves. Pure functions; thread-safe.
#pragma once

#include <cstdint>

namespace pse::rollout {

// A step in [0, steps − horizon] of a rollout of `steps` steps that starts at
// `episode_step` of environment `env`'s episode `episode`: the state before it
// and the `horizon` actions from it lie in the rollout. 0 if the rollout is
// shorter than the horizon.
int DrawSimStateStep(uint64_t seed, int env, uint64_t episode, int episode_step, int steps, int horizon);

// For whole episodes, whose length is not known ahead: whether to keep the
// state before step `step` in place of the one kept so far. True with
// probability 1 / (step + 1), which leaves every step of the episode equally
// likely to be the one kept (reservoir sampling of one).
bool KeepSimStateAt(uint64_t seed, int env, uint64_t episode, int step);

}  // namespace pse::rollout
