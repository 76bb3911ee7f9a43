#include "tools/weights_file.h"

#include <optional>

#include "core/error.h"
#include "core/file_io.h"
#include "proto/checkpoint.pb.h"

namespace pse::tools {

proto::WeightsSnapshot ReadWeightsFile(const std::string& path) {
  const std::optional<std::string> bytes = ReadWholeFile(path);
  if (!bytes) throw Error("cannot read weights file '" + path + "' (pse pull-weights writes one)");
  proto::WeightsSnapshot snapshot;
  if (snapshot.ParseFromString(*bytes) && snapshot.tensors_size() > 0) return snapshot;
  proto::Checkpoint checkpoint;  // A trainer's or learner's checkpoint holds one too.
  if (checkpoint.ParseFromString(*bytes) && checkpoint.weights().tensors_size() > 0) return checkpoint.weights();
  throw Error("'" + path + "' is neither a weights snapshot (pse pull-weights writes one) nor a checkpoint");
}

}  // namespace pse::tools
