#include "nn/eigen_policy.h"

#include <cmath>
#include <map>

#include "core/error.h"

namespace pse::nn {
namespace {

const proto::NamedTensor& Find(const std::map<std::string, const proto::NamedTensor*>& tensors, const std::string& name,
                               std::vector<int64_t> shape) {
  auto it = tensors.find(name);
  if (it == tensors.end()) throw Error("weights: snapshot has no tensor '" + name + "'");
  const proto::NamedTensor& t = *it->second;
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  if (std::vector<int64_t>(t.shape().begin(), t.shape().end()) != shape || t.data_size() != n) {
    throw Error("weights: tensor '" + name + "' has the wrong shape or size");
  }
  // A policy with NaN in it acts NaN, which every environment refuses.
  for (const float v : t.data()) {
    if (!std::isfinite(v)) throw Error("weights: tensor '" + name + "' holds NaN or infinite values");
  }
  return t;
}

Eigen::RowVectorXf Vector(const proto::NamedTensor& t) {
  return Eigen::Map<const Eigen::RowVectorXf>(t.data().data(), t.data_size());
}

void Activate(const std::string& activation, Eigen::MatrixXf* x) {
  if (activation == "tanh") {
    *x = x->array().tanh();
  } else {
    *x = x->cwiseMax(0.f);
  }
}

}  // namespace

void LayerNormRows(Eigen::MatrixXf* x, const Eigen::RowVectorXf& gain, const Eigen::RowVectorXf& bias) {
  // Column by column, the storage order, so that each step vectorises over
  // the rows (a row is strided: 3× slower at an actor's 384 × 64). Each row's
  // sums still add its columns left to right, and the square root is the
  // scalar one (Eigen's packet sqrt is not correctly rounded): the same bits
  // as the row-by-row definition (policy_test).
  if (x->cols() == 0) return;  // Nothing to normalise (and no first column to start the sums).
  const float n = static_cast<float>(x->cols());
  // Each row's sum of term(column) over its columns, left to right.
  const auto row_sums = [x](const auto& term) {
    Eigen::ArrayXf sums = term(x->col(0).array());
    for (Eigen::Index c = 1; c < x->cols(); ++c) sums += term(x->col(c).array());
    return sums;
  };
  Eigen::ArrayXf mean = row_sums([](const auto& col) { return col; });
  mean /= n;
  x->array().colwise() -= mean;
  Eigen::ArrayXf stddev = row_sums([](const auto& col) { return col.square(); });  // Sums of squares, then:
  for (Eigen::Index r = 0; r < stddev.size(); ++r) stddev(r) = std::sqrt(stddev(r) / n + 1e-5f);
  for (Eigen::Index c = 0; c < x->cols(); ++c) x->col(c) = (x->col(c).array() / stddev * gain(c) + bias(c)).matrix();
}

EigenPolicy EigenPolicy::FromSnapshot(const proto::WeightsSnapshot& snapshot) {
  std::map<std::string, const proto::NamedTensor*> tensors;
  for (const auto& t : snapshot.tensors()) tensors[t.name()] = &t;
  if (snapshot.spec().network() != proto::MLP) {
    throw Error("weights: the " + proto::Network_Name(snapshot.spec().network()) +
                " network runs in LibTorch only (pse train, pse eval); actors and robots run MLP policies");
  }
  EigenPolicy p;
  p.spec_ = snapshot.spec();
  p.version_ = snapshot.version();
  const int obs = static_cast<int>(p.spec_.obs_dim());
  const int out = static_cast<int>(p.spec_.action_dim());
  if (obs <= 0 || out <= 0) throw Error("weights: model spec has no observation or action size");
  if (p.spec_.feature_norm()) {
    p.input_gain_ = Vector(Find(tensors, "actor.input_norm.weight", {obs}));
    p.input_bias_ = Vector(Find(tensors, "actor.input_norm.bias", {obs}));
  }
  int in = obs;
  for (int i = 0; i < p.spec_.hidden_sizes_size(); ++i) {
    const int h = static_cast<int>(p.spec_.hidden_sizes(i));
    if (h <= 0) throw Error("weights: hidden layer " + std::to_string(i) + " has no units");
    const std::string prefix = "actor.fc" + std::to_string(i);
    Layer layer;
    const auto& w = Find(tensors, prefix + ".weight", {h, in});
    layer.weight_t = Eigen::Map<const RowMatrix>(w.data().data(), h, in).transpose();
    layer.bias = Vector(Find(tensors, prefix + ".bias", {h}));
    layer.norm_gain = Vector(Find(tensors, "actor.ln" + std::to_string(i) + ".weight", {h}));
    layer.norm_bias = Vector(Find(tensors, "actor.ln" + std::to_string(i) + ".bias", {h}));
    p.hidden_.push_back(std::move(layer));
    in = h;
  }
  const auto& w = Find(tensors, "actor.head.weight", {out, in});
  p.head_.weight_t = Eigen::Map<const RowMatrix>(w.data().data(), out, in).transpose();
  p.head_.bias = Vector(Find(tensors, "actor.head.bias", {out}));
  if (!p.spec_.discrete_actions()) {
    p.log_std_ = Vector(Find(tensors, "actor.log_std", {out}));
    // σ = exp(log σ) overflows a float above 88; far below that it is no policy.
    if (p.log_std_.maxCoeff() > kMaxLogStd) {
      throw Error("weights: actor.log_std reaches " + std::to_string(p.log_std_.maxCoeff()) + ", above " +
                  std::to_string(kMaxLogStd) + " (σ ≈ 5e8): a diverged learner's");
    }
  }
  return p;
}

Eigen::MatrixXf EigenPolicy::Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const {
  if (obs.cols() != static_cast<Eigen::Index>(spec_.obs_dim())) {
    throw Error("policy: observation has " + std::to_string(obs.cols()) + " values, the network takes " +
                std::to_string(spec_.obs_dim()));
  }
  Eigen::MatrixXf x = obs;
  if (input_gain_.size() > 0) LayerNormRows(&x, input_gain_, input_bias_);
  for (const Layer& layer : hidden_) {
    Eigen::MatrixXf y = x * layer.weight_t;
    y.rowwise() += layer.bias;
    Activate(spec_.activation(), &y);
    LayerNormRows(&y, layer.norm_gain, layer.norm_bias);
    x = std::move(y);
  }
  Eigen::MatrixXf out = x * head_.weight_t;
  out.rowwise() += head_.bias;
  if (spec_.squash_means() && !spec_.discrete_actions()) out = out.array().tanh().matrix();
  return out;
}

}  // namespace pse::nn
