// Every task's read-only spec — sizes, layouts, anchors — had without building
// a world, and the environment options of a run: what a process that only
// validates or sizes data (the replay service, the learners' batch checks)
// needs, so that it links no physics. The tasks' constructors build their
// specs with the same functions, so the two cannot drift apart.
#pragma once

#include "proto/config.pb.h"
#include "sim/env_options.h"
#include "sim/task_spec.h"

namespace pse::sim {

// The spec MakeTask(task, options)->spec() has. Throws pse::Error for TASK_UNSPECIFIED.
TaskSpec MakeTaskSpec(proto::Task task, const EnvOptions& options = {});

// Adds the t / T slot that EnvOptions.state_episode_progress appends to the state.
void AppendEpisodeProgress(TaskSpec* spec);

// Env options of a run, from its validated config.
EnvOptions EnvOptionsFromConfig(const proto::ExperimentConfig& config);

// The wildlife slip model an env.slip value names.
GridSlip GridSlipOf(proto::EnvConfig::Slip slip);

}  // namespace pse::sim
