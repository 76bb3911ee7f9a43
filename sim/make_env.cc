#include "sim/make_env.h"

#include "core/error.h"
#include "sim/tasks/episode_progress.h"
#include "sim/tasks/formation_change.h"
#include "sim/tasks/navigation.h"
#include "sim/tasks/predator_prey.h"
#include "sim/tasks/wildlife.h"

namespace pse::sim {

namespace {

std::shared_ptr<const Task> MakeBareTask(proto::Task task, const EnvOptions& options) {
  switch (task) {
    case proto::FORMATION_CHANGE: return std::make_shared<FormationChangeTask>(8, options.discrete_wheels, options.formation_change);
    case proto::NAVIGATION: return std::make_shared<NavigationTask>(NavigationOptions{options.mpe_self_collision});
    case proto::PREDATOR_PREY: return std::make_shared<PredatorPreyTask>();
    case proto::WILDLIFE: return std::make_shared<WildlifeTask>(options.grid_size, options.grid_slip);
    default: throw Error("sim: no such task (" + std::to_string(static_cast<int>(task)) + ")");
  }
}

}  // namespace

std::shared_ptr<const Task> MakeTask(proto::Task task, const EnvOptions& options) {
  std::shared_ptr<const Task> bare = MakeBareTask(task, options);
  if (!options.state_episode_progress) return bare;
  return std::make_shared<EpisodeProgressTask>(std::move(bare));
}

std::unique_ptr<Env> MakeEnv(proto::Task task, const EnvOptions& options) {
  return std::make_unique<Env>(MakeTask(task, options), options);
}

proto::Task ParseTaskName(const std::string& name) {
  if (name == "formation_change") return proto::FORMATION_CHANGE;
  if (name == "navigation") return proto::NAVIGATION;
  if (name == "predator_prey") return proto::PREDATOR_PREY;
  if (name == "wildlife") return proto::WILDLIFE;
  throw Error("unknown task '" + name + "' (choose formation_change, navigation, predator_prey or wildlife)");
}

std::string TaskName(proto::Task task) {
  switch (task) {
    case proto::FORMATION_CHANGE: return "formation_change";
    case proto::NAVIGATION: return "navigation";
    case proto::PREDATOR_PREY: return "predator_prey";
    case proto::WILDLIFE: return "wildlife";
    default: return "unspecified";
  }
}

}  // namespace pse::sim
