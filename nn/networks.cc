#include "nn/networks.h"

#include <cmath>
#include <map>

#include "core/error.h"
#include "nn/eigen_tanh.h"

namespace pse::nn {
namespace {

void OrthogonalInit(torch::nn::Linear layer, double gain) {
  torch::NoGradGuard no_grad;
  torch::nn::init::orthogonal_(layer->weight, gain);
  torch::nn::init::zeros_(layer->bias);
}

std::vector<int> Hidden(const proto::ModelSpec& spec) {
  std::vector<int> h(spec.hidden_sizes().begin(), spec.hidden_sizes().end());
  return h;
}

}  // namespace

GraphNetOptions GraphOptionsOf(const proto::ModelSpec& spec) {
  GraphNetOptions o;
  o.agents = static_cast<int>(spec.num_agents());
  o.image_side = static_cast<int>(spec.image_side());
  o.num_actions = static_cast<int>(spec.action_dim());
  o.equivariant = spec.network() == proto::EQ_MPN;
  const proto::GraphNetConfig& g = spec.graph();
  auto list = [](const auto& field, std::vector<int> fallback) {
    return field.empty() ? fallback : std::vector<int>(field.begin(), field.end());
  };
  o.channels = list(g.channels(), o.channels);
  o.kernels = list(g.kernels(), o.kernels);
  o.strides = list(g.strides(), o.strides);
  o.message_sizes = list(g.message_sizes(), o.message_sizes);
  return o;
}

proto::GraphNetConfig CompleteGraphConfig(const proto::GraphNetConfig& config) {
  const GraphNetOptions defaults;
  proto::GraphNetConfig out = config;
  auto fill = [](const std::vector<int>& values, google::protobuf::RepeatedField<uint32_t>* field) {
    if (!field->empty()) return;
    for (int v : values) field->Add(static_cast<uint32_t>(v));
  };
  fill(defaults.channels, out.mutable_channels());
  fill(defaults.kernels, out.mutable_kernels());
  fill(defaults.strides, out.mutable_strides());
  fill(defaults.message_sizes, out.mutable_message_sizes());
  return out;
}

MlpTrunkImpl::MlpTrunkImpl(int input, const std::vector<int>& hidden, bool feature_norm, const std::string& activation)
    : tanh_(activation == "tanh"), output_(input) {
  if (feature_norm) input_norm_ = register_module("input_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({input})));
  int in = input;
  for (size_t i = 0; i < hidden.size(); ++i) {
    auto fc = register_module("fc" + std::to_string(i), torch::nn::Linear(in, hidden[i]));
    OrthogonalInit(fc, tanh_ ? 5.0 / 3.0 : std::sqrt(2.0));  // torch.nn.init.calculate_gain.
    fc_.push_back(fc);
    ln_.push_back(register_module("ln" + std::to_string(i), torch::nn::LayerNorm(torch::nn::LayerNormOptions({hidden[i]}))));
    in = hidden[i];
  }
  output_ = in;
}

torch::Tensor MlpTrunkImpl::forward(torch::Tensor x) {
  if (!input_norm_.is_empty()) x = input_norm_(x);
  for (size_t i = 0; i < fc_.size(); ++i) {
    x = fc_[i](x);
    x = tanh_ ? EigenTanh(x) : torch::relu(x);
    x = ln_[i](x);
  }
  return x;
}

ActorImpl::ActorImpl(const proto::ModelSpec& spec) : spec_(spec) {
  if (spec.network() != proto::MLP) {
    if (!spec.discrete_actions()) throw Error("networks: MPN and EQ-MPN need discrete actions");
    graph_ = register_module("graph", GraphPolicy(GraphOptionsOf(spec)));
    return;
  }
  // The trunk's layers are registered flat ("fc0", "ln0", "head", …), so the
  // parameter names are the snapshot's and the Eigen policy's.
  const std::vector<int> hidden = Hidden(spec);
  trunk_ = MlpTrunk(static_cast<int>(spec.obs_dim()), hidden, spec.feature_norm(), spec.activation());
  for (auto& item : trunk_->named_children()) register_module(item.key(), item.value());
  head_ = register_module("head", torch::nn::Linear(trunk_->output_size(), static_cast<int>(spec.action_dim())));
  OrthogonalInit(head_, 0.01);
  if (!spec.discrete_actions()) log_std_ = register_parameter("log_std", torch::zeros({static_cast<int64_t>(spec.action_dim())}));
}

torch::Tensor ActorImpl::forward(torch::Tensor obs) { return graph_ ? graph_(obs) : head_(trunk_(obs)); }

CriticImpl::CriticImpl(const proto::ModelSpec& spec) {
  if (spec.network() != proto::MLP) {
    agents_ = spec.num_agents();
    obs_dim_ = spec.obs_dim();
    if (spec.state_dim() != agents_ * obs_dim_) {
      throw Error("networks: MPN / EQ-MPN critics need a state of one observation per agent (" +
                  std::to_string(agents_ * obs_dim_) + " values), got " + std::to_string(spec.state_dim()));
    }
    graph_ = register_module("graph", GraphValue(GraphOptionsOf(spec)));
    return;
  }
  trunk_ = MlpTrunk(static_cast<int>(spec.state_dim()), Hidden(spec), spec.feature_norm(), spec.activation());
  for (auto& item : trunk_->named_children()) register_module(item.key(), item.value());
  head_ = register_module("head", torch::nn::Linear(trunk_->output_size(), 1));
  OrthogonalInit(head_, 1.0);
}

torch::Tensor CriticImpl::forward(torch::Tensor state) {
  if (!graph_) return head_(trunk_(state));
  const int64_t batch = state.size(0);
  return graph_(state.reshape({batch * agents_, obs_dim_})).view({batch, agents_}).mean(1, /*keepdim=*/true);
}

proto::NamedTensor ToNamedTensor(const std::string& name, const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  proto::NamedTensor out;
  out.set_name(name);
  for (int64_t d : c.sizes()) out.add_shape(d);
  out.mutable_data()->Add(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  return out;
}

torch::Tensor FromNamedTensor(const proto::NamedTensor& t) {
  std::vector<int64_t> shape(t.shape().begin(), t.shape().end());
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  if (n != t.data_size()) throw Error("weights: tensor '" + t.name() + "' has " + std::to_string(t.data_size()) +
                                      " values for its shape");
  return torch::from_blob(const_cast<float*>(t.data().data()), shape, torch::kFloat32).clone();
}

void AppendModuleTensors(const torch::nn::Module& module, const std::string& prefix, proto::WeightsSnapshot* snapshot) {
  for (const auto& p : module.named_parameters()) *snapshot->add_tensors() = ToNamedTensor(prefix + p.key(), p.value());
}

void LoadModuleTensors(const proto::WeightsSnapshot& snapshot, const std::string& prefix, torch::nn::Module& module) {
  std::map<std::string, const proto::NamedTensor*> tensors;
  for (const auto& t : snapshot.tensors()) tensors[t.name()] = &t;
  torch::NoGradGuard no_grad;
  for (auto& p : module.named_parameters()) {
    auto it = tensors.find(prefix + p.key());
    if (it == tensors.end()) throw Error("weights: snapshot has no tensor '" + prefix + p.key() + "'");
    const torch::Tensor value = FromNamedTensor(*it->second);
    if (value.sizes() != p.value().sizes()) throw Error("weights: tensor '" + prefix + p.key() + "' has the wrong shape");
    p.value().copy_(value);
  }
}

proto::WeightsSnapshot ToSnapshot(Actor& actor, Critic& critic, const proto::ModelSpec& spec) {
  proto::WeightsSnapshot s;
  *s.mutable_spec() = spec;
  AppendModuleTensors(*actor, "actor.", &s);
  AppendModuleTensors(*critic, "critic.", &s);
  return s;
}

void LoadSnapshot(const proto::WeightsSnapshot& snapshot, Actor& actor, Critic& critic) {
  LoadModuleTensors(snapshot, "actor.", *actor);
  LoadModuleTensors(snapshot, "critic.", *critic);
}

}  // namespace pse::nn
