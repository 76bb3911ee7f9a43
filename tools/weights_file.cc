#include "tools/weights_file.h"

#include <optional>

#include "core/error.h"
#include "core/file_io.h"
#include "learner/checkpoint/checkpoint_digest.h"
#include "proto/checkpoint.pb.h"

namespace pse::tools {

proto::WeightsSnapshot ReadWeightsFile(const std::string& path) {
  const std::optional<std::string> bytes = ReadWholeFile(path);
  if (!bytes) throw Error("cannot read weights file '" + path + "' (pse pull-weights writes one)");
  proto::WeightsSnapshot snapshot;
  if (snapshot.ParseFromString(*bytes) && snapshot.tensors_size() > 0) return snapshot;
  proto::Checkpoint checkpoint;  // A trainer's or learner's checkpoint holds one too.
  const std::string problem = learner::OpenCheckpoint(*bytes, &checkpoint);
  if (problem.empty() && checkpoint.weights().tensors_size() > 0) return checkpoint.weights();
  if (checkpoint.has_payload_sha256()) throw Error("checkpoint '" + path + "' " + problem);
  throw Error("'" + path + "' is neither a weights snapshot (pse pull-weights writes one) nor a checkpoint");
}

void FitEnvToPolicy(proto::Task task, const proto::ModelSpec& spec, sim::EnvOptions* env) {
  env->discrete_wheels = task == proto::FORMATION_CHANGE && spec.discrete_actions();
  if (spec.image_side() > 0) env->grid_size = static_cast<int>(spec.image_side() / 3);  // Wildlife.
}

}  // namespace pse::tools
