// Builds tasks and environments by name or proto enum: the one registry of tasks.
#pragma once

#include <memory>
#include <string>

#include "proto/config.pb.h"
#include "sim/env.h"
#include "sim/task_specs.h"  // EnvOptionsFromConfig, MakeTaskSpec.

namespace pse::sim {

// The shared, read-only task. Throws pse::Error for TASK_UNSPECIFIED.
std::shared_ptr<const Task> MakeTask(proto::Task task, const EnvOptions& options = {});

std::unique_ptr<Env> MakeEnv(proto::Task task, const EnvOptions& options);


// "formation_change" | "navigation" | "predator_prey" | "wildlife" -> enum; throws pse::Error naming the choices.
proto::Task ParseTaskName(const std::string& name);
std::string TaskName(proto::Task task);

}  // namespace pse::sim
