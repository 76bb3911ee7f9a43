#include "tools/export_actor.h"

#include <map>

#include "nn/onnx_export.h"
#include "nn/torchscript_export.h"
#include "sim/make_env.h"
#include "sim/tasks/formation_change.h"

namespace pse::tools {
namespace {

bool IsOnnx(const std::string& path) { return path.size() >= 5 && path.compare(path.size() - 5, 5, ".onnx") == 0; }

std::string ActionMeaning(proto::Task task, bool discrete) {
  using FC = sim::FormationChangeTask;
  if (task != proto::FORMATION_CHANGE) return "the task's actions: docs/tasks.md (" + sim::TaskName(task) + ")";
  const std::string wheels =
      "wheel speeds (left, right), each clipped to [-1, 1] and scaled by " + std::to_string(FC::kMaxWheelSpeed) +
      " m/s; differential drive with a " + std::to_string(FC::kAxle) +
      " m axle: linear.x = (left + right) / 2, angular.z = (right - left) / axle";
  if (!discrete) return "mean: " + wheels;
  return "action index a: left = -1 + 0.2 * (a / 11), right = -1 + 0.2 * (a % 11) (integer division), as " + wheels;
}

}  // namespace

std::string ExportKind(const std::string& path) { return IsOnnx(path) ? "ONNX model" : "TorchScript module"; }

void ExportActor(const proto::WeightsSnapshot& snapshot, const std::string& path, std::optional<proto::Task> task) {
  if (!IsOnnx(path)) {
    nn::ExportTorchScript(snapshot, path);
    return;
  }
  std::map<std::string, std::string> metadata;
  if (task) {
    metadata["pse.task"] = sim::TaskName(*task);
    metadata["pse.action_meaning"] = ActionMeaning(*task, snapshot.spec().discrete_actions());
  }
  nn::ExportOnnx(snapshot, path, metadata);
}

}  // namespace pse::tools
