#include "nn/onnx_export.h"

#include <google/protobuf/text_format.h>
#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "nn/eigen_policy.h"

namespace pse::nn {
namespace {

constexpr int kOpset = 17;  // The first with LayerNormalization; ONNX 1.12 (Debian 12) checks it.

// Builds the graph node by node; every value has a unique name.
class GraphBuilder {
 public:
  explicit GraphBuilder(onnx::GraphProto* graph) : graph_(graph) {}

  // A float initializer from a snapshot tensor, with its shape.
  std::string Tensor(const proto::NamedTensor& t) {
    onnx::TensorProto* init = graph_->add_initializer();
    init->set_name(t.name());
    init->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : t.shape()) init->add_dims(d);
    *init->mutable_float_data() = t.data();
    return t.name();
  }

  std::string Node(const std::string& op, std::vector<std::string> inputs, const std::string& output = "") {
    onnx::NodeProto* node = graph_->add_node();
    node->set_op_type(op);
    node->set_name(op + "_" + std::to_string(graph_->node_size()));
    for (auto& in : inputs) node->add_input(std::move(in));
    const std::string out = output.empty() ? node->name() + "_out" : output;
    node->add_output(out);
    last_ = node;
    return out;
  }
  // Attributes of the node added last.
  void IntAttribute(const std::string& name, int64_t value) {
    onnx::AttributeProto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(value);
  }
  void FloatAttribute(const std::string& name, float value) {
    onnx::AttributeProto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::FLOAT);
    a->set_f(value);
  }

  // Linear as torch::nn::Linear: x·Wᵀ + b with W stored [out, in].
  std::string Linear(const std::string& x, const proto::NamedTensor& weight, const proto::NamedTensor& bias) {
    const std::string out = Node("Gemm", {x, Tensor(weight), Tensor(bias)});
    IntAttribute("transB", 1);
    return out;
  }
  // LayerNorm over the last axis, ε = 1e-5 (biased variance), as LayerNormRows.
  std::string LayerNorm(const std::string& x, const proto::NamedTensor& gain, const proto::NamedTensor& bias) {
    const std::string out = Node("LayerNormalization", {x, Tensor(gain), Tensor(bias)});
    IntAttribute("axis", -1);
    FloatAttribute("epsilon", 1e-5f);
    return out;
  }

  // A float (or int64) value of shape [batch, width] (width 0: [batch]).
  void Value(google::protobuf::RepeatedPtrField<onnx::ValueInfoProto>* where, const std::string& name, int elem_type,
             int64_t width) {
    onnx::ValueInfoProto* v = where->Add();
    v->set_name(name);
    onnx::TypeProto_Tensor* t = v->mutable_type()->mutable_tensor_type();
    t->set_elem_type(elem_type);
    t->mutable_shape()->add_dim()->set_dim_param("batch");
    if (width > 0) t->mutable_shape()->add_dim()->set_dim_value(width);
  }

 private:
  onnx::GraphProto* graph_;
  onnx::NodeProto* last_ = nullptr;
};

void AddMetadata(onnx::ModelProto* model, const std::string& key, const std::string& value) {
  onnx::StringStringEntryProto* e = model->add_metadata_props();
  e->set_key(key);
  e->set_value(value);
}

}  // namespace

std::string OnnxModelBytes(const proto::WeightsSnapshot& snapshot,
                           const std::map<std::string, std::string>& extra_metadata) {
  if (snapshot.spec().network() != proto::MLP) {
    throw Error("onnx export: the " + proto::Network_Name(snapshot.spec().network()) +
                " network has no ONNX export (its message passing runs in LibTorch only); export an MLP policy");
  }
  EigenPolicy::FromSnapshot(snapshot);  // Every tensor present with its shape, or a clear error.
  std::map<std::string, const proto::NamedTensor*> tensors;
  for (const auto& t : snapshot.tensors()) tensors[t.name()] = &t;
  auto tensor = [&](const std::string& name) -> const proto::NamedTensor& { return *tensors.at(name); };

  const proto::ModelSpec& spec = snapshot.spec();
  onnx::ModelProto model;
  model.set_ir_version(8);  // ONNX 1.10+; what opset 17 models carry.
  model.set_producer_name("pse");
  model.set_doc_string("pse policy actor (run " + snapshot.run_id() + ", version " + std::to_string(snapshot.version()) +
                       "): see nn/onnx_export.h");
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOpset);
  onnx::GraphProto* graph = model.mutable_graph();
  graph->set_name("pse_actor");
  GraphBuilder g(graph);

  std::string x = "obs";
  if (spec.feature_norm()) x = g.LayerNorm(x, tensor("actor.input_norm.weight"), tensor("actor.input_norm.bias"));
  for (int i = 0; i < spec.hidden_sizes_size(); ++i) {
    const std::string n = std::to_string(i);
    x = g.Linear(x, tensor("actor.fc" + n + ".weight"), tensor("actor.fc" + n + ".bias"));
    x = g.Node(spec.activation() == "tanh" ? "Tanh" : "Relu", {x});
    x = g.LayerNorm(x, tensor("actor.ln" + n + ".weight"), tensor("actor.ln" + n + ".bias"));
  }
  const bool discrete = spec.discrete_actions();
  const std::string head_name = discrete ? "logits" : "mean";
  if (!discrete && spec.squash_means()) {
    g.Node("Tanh", {g.Linear(x, tensor("actor.head.weight"), tensor("actor.head.bias"))}, head_name);
  } else {
    g.Node("Identity", {g.Linear(x, tensor("actor.head.weight"), tensor("actor.head.bias"))}, head_name);
  }
  if (discrete) {
    g.Node("ArgMax", {head_name}, "action");
    g.IntAttribute("axis", 1);
    g.IntAttribute("keepdims", 0);
  } else {
    g.Node("Identity", {head_name}, "action");
  }
  const int64_t obs_dim = spec.obs_dim(), action_dim = spec.action_dim();
  g.Value(graph->mutable_input(), "obs", onnx::TensorProto::FLOAT, obs_dim);
  g.Value(graph->mutable_output(), head_name, onnx::TensorProto::FLOAT, action_dim);
  g.Value(graph->mutable_output(), "action", discrete ? onnx::TensorProto::INT64 : onnx::TensorProto::FLOAT,
          discrete ? 0 : action_dim);

  std::string spec_text;
  google::protobuf::TextFormat::PrintToString(spec, &spec_text);
  AddMetadata(&model, "pse.obs_dim", std::to_string(obs_dim));
  AddMetadata(&model, "pse.action_dim", std::to_string(action_dim));
  AddMetadata(&model, "pse.discrete_actions", discrete ? "true" : "false");
  AddMetadata(&model, "pse.obs_slots", spec.obs_slots());
  AddMetadata(&model, "pse.run", snapshot.run_id());
  AddMetadata(&model, "pse.version", std::to_string(snapshot.version()));
  AddMetadata(&model, "pse.algorithm", proto::Algorithm_Name(snapshot.algorithm()));
  AddMetadata(&model, "pse.spec", spec_text);
  for (const auto& [key, value] : extra_metadata) AddMetadata(&model, key, value);

  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw Error(std::string("onnx export: the ONNX checker rejected the graph: ") + e.what());
  }
  return model.SerializeAsString();
}

void ExportOnnx(const proto::WeightsSnapshot& snapshot, const std::string& path,
                const std::map<std::string, std::string>& extra_metadata) {
  WriteFileAtomically(path, OnnxModelBytes(snapshot, extra_metadata));
}

}  // namespace pse::nn
