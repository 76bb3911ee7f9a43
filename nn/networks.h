// The shared actor and the centralised critic as LibTorch modules, and their
// conversion to and from WeightsSnapshot. Includes LibTorch: only learner code
// and tests include this header.
//
// Actor: parameter sharing across homogeneous agents (one network, one row per
// agent). Layout mirrors nn/eigen_policy.h exactly; tensor names are the
// snapshot names ("actor.fc0.weight", …). Orthogonal initialisation (gain √2
// for hidden layers, 0.01 for the policy head, 1 for the value head), as the
// reference MAPPO. Not thread-safe.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "nn/graph_networks.h"
#include "proto/weights.pb.h"

namespace pse::nn {

// The MPN / EQ-MPN options a model spec names (spec.network() ≠ MLP).
GraphNetOptions GraphOptionsOf(const proto::ModelSpec& spec);
// `config` with every empty size list set to GraphNetOptions' default.
proto::GraphNetConfig CompleteGraphConfig(const proto::GraphNetConfig& config);

// Input LayerNorm (optional), then Linear → activation → LayerNorm per hidden size.
class MlpTrunkImpl : public torch::nn::Module {
 public:
  MlpTrunkImpl(int input, const std::vector<int>& hidden, bool feature_norm, const std::string& activation);
  torch::Tensor forward(torch::Tensor x);
  int output_size() const { return output_; }

 private:
  torch::nn::LayerNorm input_norm_{nullptr};
  std::vector<torch::nn::Linear> fc_;
  std::vector<torch::nn::LayerNorm> ln_;
  bool tanh_;
  int output_;
};
TORCH_MODULE(MlpTrunk);

// An MLP, or (spec.network MPN / EQ-MPN) a graph network over whole joint
// observations: rows in groups of num_agents, registered as "graph.*".
class ActorImpl : public torch::nn::Module {
 public:
  explicit ActorImpl(const proto::ModelSpec& spec);
  // Logits (discrete) or means (continuous), one row per observation row.
  torch::Tensor forward(torch::Tensor obs);
  torch::Tensor log_std() const { return log_std_; }  // Undefined for discrete actions.
  const proto::ModelSpec& spec() const { return spec_; }

 private:
  proto::ModelSpec spec_;
  MlpTrunk trunk_{nullptr};
  torch::nn::Linear head_{nullptr};
  torch::Tensor log_std_;
  GraphPolicy graph_{nullptr};
};
TORCH_MODULE(Actor);

// An MLP on the global state, or (MPN / EQ-MPN) the graph network's value
// head on the state's drone blocks (each a drone's observation), averaged
// over the drones.
class CriticImpl : public torch::nn::Module {
 public:
  explicit CriticImpl(const proto::ModelSpec& spec);
  torch::Tensor forward(torch::Tensor state);  // batch × 1.

 private:
  MlpTrunk trunk_{nullptr};
  torch::nn::Linear head_{nullptr};
  GraphValue graph_{nullptr};
  int64_t agents_ = 1, obs_dim_ = 0;
};
TORCH_MODULE(Critic);

// Every parameter of both networks, named "actor.*" / "critic.*".
proto::WeightsSnapshot ToSnapshot(Actor& actor, Critic& critic, const proto::ModelSpec& spec);
// Copies snapshot tensors into the networks; throws pse::Error naming a
// missing tensor or a shape mismatch.
void LoadSnapshot(const proto::WeightsSnapshot& snapshot, Actor& actor, Critic& critic);

// Any module's parameters into a snapshot as "<prefix><name>", and back
// (throws pse::Error naming a missing tensor or a shape mismatch): learners
// with other networks (QMIX's mixer, target networks) use these.
void AppendModuleTensors(const torch::nn::Module& module, const std::string& prefix, proto::WeightsSnapshot* snapshot);
void LoadModuleTensors(const proto::WeightsSnapshot& snapshot, const std::string& prefix, torch::nn::Module& module);

// A tensor as NamedTensor (contiguous float32) and back.
proto::NamedTensor ToNamedTensor(const std::string& name, const torch::Tensor& t);
torch::Tensor FromNamedTensor(const proto::NamedTensor& t);

}  // namespace pse::nn
