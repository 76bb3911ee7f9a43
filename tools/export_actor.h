// Writes a snapshot's actor for a robot stack, in the format its file name
// asks for: ".onnx" an ONNX model (nn/onnx_export.h), anything else a
// TorchScript module (nn/torchscript_export.h). What pse export and
// pse pull-weights --export share.
#pragma once

#include <optional>
#include <string>

#include "proto/common.pb.h"
#include "proto/weights.pb.h"

namespace pse::tools {

// With `task` known, the ONNX metadata also names it (pse.task) and says what
// the action means (pse.action_meaning: formation change's wheel speeds).
// Throws pse::Error as the exporters do.
void ExportActor(const proto::WeightsSnapshot& snapshot, const std::string& path, std::optional<proto::Task> task);

// "ONNX model" or "TorchScript module": what ExportActor writes to `path`.
std::string ExportKind(const std::string& path);

}  // namespace pse::tools
