// Exports a policy snapshot's actor as an ONNX model, the format robot stacks
// load (ONNX Runtime, TensorRT, OpenVINO), so a robot runs the policy with no
// pse and no LibTorch:
//
//   session = onnxruntime.InferenceSession("policy.onnx")
//   out, action = session.run(None, {"obs": obs})   # obs: float32 [batch, obs_dim]
//
// Outputs: "logits" (discrete, [batch, num_actions]) or "mean" (continuous,
// [batch, action_dim]) — exactly EigenPolicy::Forward — and "action", the
// mode a robot drives: the argmax index (int64 [batch]) or the mean itself
// (continuous means are not clipped: the environment clips, as in training).
// The graph is opset 17 (LayerNormalization), built from Debian's libonnx
// schema and checked with its checker before it is written. The model's
// metadata carries the interface: pse.obs_dim, pse.action_dim,
// pse.discrete_actions, pse.obs_slots, pse.run, pse.version, pse.algorithm,
// pse.spec (the ModelSpec as protobuf text), and what the caller adds (the
// task's action meaning, e.g. the mapping to wheel speeds).
#pragma once

#include <map>
#include <string>

#include "proto/weights.pb.h"

namespace pse::nn {

// The ONNX model's bytes (a serialized onnx.ModelProto). Throws pse::Error
// for a malformed snapshot (as EigenPolicy::FromSnapshot does), for a network
// other than the MLP (MPN / EQ-MPN are refused by name), or if the checker
// rejects the graph.
std::string OnnxModelBytes(const proto::WeightsSnapshot& snapshot,
                           const std::map<std::string, std::string>& extra_metadata = {});

// OnnxModelBytes written atomically to `path`.
void ExportOnnx(const proto::WeightsSnapshot& snapshot, const std::string& path,
                const std::map<std::string, std::string>& extra_metadata = {});

}  // namespace pse::nn
