// Exports a policy snapshot's actor as a TorchScript module, so a robot (or a
// Python notebook) can run it with nothing but LibTorch — no DDS, no pse:
//
//   policy = torch.jit.load("policy.pt")
//   logits_or_means = policy(obs)   # obs: [obs_dim] or [batch, obs_dim]
//   action = policy.act(obs)        # argmax index (discrete) or the mean
//
// The module computes exactly EigenPolicy::Forward (input LayerNorm, Linear →
// activation → LayerNorm per hidden layer, Linear head). The snapshot's run,
// version, algorithm and model spec travel as the extra file "pse_spec.txt"
// (protobuf text format; Python: torch.jit.load(p, _extra_files={"pse_spec.txt": ""})). Continuous means are not
// clipped: the environment clips actions to its bounds, as in training.
#pragma once

#include <string>

#include "proto/weights.pb.h"

namespace pse::nn {

// Throws pse::Error if the snapshot is malformed (as EigenPolicy::FromSnapshot
// does) or the file cannot be written.
void ExportTorchScript(const proto::WeightsSnapshot& snapshot, const std::string& path);

}  // namespace pse::nn
