// `pse train` for QMIX and MADDPG: rounds of one whole episode per
// environment (ε-greedy or noisy actions from the current weights, the first
// `random_episodes` uniformly random) into the replay table the service uses
// (replay/offpolicy_table.h), then one update per collected episode on
// `batch_episodes` sampled episodes ("train every episode", supplement
// Table 2). λ's k counts rounds. Train() dispatches here by algorithm.
// A resumed run restores networks, targets, optimiser and counters but
// starts with an empty table (the table is not checkpointed).
#pragma once

#include "train/symmetry_source.h"
#include "train/trainer.h"

namespace pse::train {

TrainSummary TrainOffPolicy(const TrainOptions& options, SymmetrySource& symmetry);

// Its CSV columns: the first four as MAPPO's (tools read env_steps and
// mean_return by position), then the off-policy losses.
extern const char* const kOffPolicyCsvHeader;

}  // namespace pse::train
