#include "nn/torchscript_export.h"

#include <google/protobuf/text_format.h>
#include <torch/script.h>

#include <map>
#include <sstream>

#include "core/error.h"
#include "nn/eigen_policy.h"

namespace pse::nn {
namespace {

torch::Tensor ToTensor(const proto::NamedTensor& t) {
  std::vector<int64_t> shape(t.shape().begin(), t.shape().end());
  return torch::from_blob(const_cast<float*>(t.data().data()), shape, torch::kFloat32).clone();
}

// TorchScript source for the actor; attribute names are the snapshot's with
// "actor." dropped and dots made underscores (fc0.weight → fc0_weight).
std::string ActorSource(const proto::ModelSpec& spec) {
  const std::string activation = spec.activation() == "tanh" ? "torch.tanh" : "torch.relu";
  std::ostringstream s;
  s << "def forward(self, obs: Tensor) -> Tensor:\n"
    << "    x = obs\n";
  if (spec.feature_norm()) {
    s << "    x = torch.layer_norm(x, [" << spec.obs_dim() << "], self.input_norm_weight, self.input_norm_bias, 1e-5)\n";
  }
  for (int i = 0; i < spec.hidden_sizes_size(); ++i) {
    s << "    x = " << activation << "(torch.matmul(x, self.fc" << i << "_weight.t()) + self.fc" << i << "_bias)\n"
      << "    x = torch.layer_norm(x, [" << spec.hidden_sizes(i) << "], self.ln" << i << "_weight, self.ln" << i
      << "_bias, 1e-5)\n";
  }
  s << "    return torch.matmul(x, self.head_weight.t()) + self.head_bias\n\n"
    << "def act(self, obs: Tensor) -> Tensor:\n";
  s << (spec.discrete_actions() ? "    return torch.argmax(self.forward(obs), dim=-1)\n"
        : spec.squash_means()   ? "    return torch.tanh(self.forward(obs))\n"
                                : "    return self.forward(obs)\n");
  return s.str();
}

}  // namespace

void ExportTorchScript(const proto::WeightsSnapshot& snapshot, const std::string& path) {
  EigenPolicy::FromSnapshot(snapshot);  // Validates every tensor the module needs, with clear errors.
  torch::jit::Module module("PsePolicy");
  for (const proto::NamedTensor& t : snapshot.tensors()) {
    if (t.name().rfind("actor.", 0) != 0 || t.name() == "actor.log_std") continue;
    std::string name = t.name().substr(6);
    for (char& c : name) c = c == '.' ? '_' : c;
    module.register_parameter(name, ToTensor(t), /*is_buffer=*/false);
  }
  try {
    module.define(ActorSource(snapshot.spec()));
    module.eval();
    proto::WeightsSnapshot header = snapshot;
    header.clear_tensors();
    std::string text;
    google::protobuf::TextFormat::PrintToString(header, &text);
    module.save(path, {{"pse_spec.txt", text}});
  } catch (const c10::Error& e) {
    throw Error("export: cannot write TorchScript module " + path + ": " + e.what_without_backtrace());
  }
}

}  // namespace pse::nn
