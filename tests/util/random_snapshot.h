// A snapshot of an MLP actor with random weights, laid out as nn::ToSnapshot
// lays it out ("actor.*" tensors), built without LibTorch: for tests of what
// runs the Eigen path (exports, robots' policy nodes).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "proto/weights.pb.h"

namespace pse::testing {

inline proto::WeightsSnapshot RandomMlpSnapshot(const proto::ModelSpec& spec, uint64_t seed, double scale = 0.5) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.f, static_cast<float>(scale));
  proto::WeightsSnapshot s;
  s.set_run_id("test");
  s.set_version(1);
  *s.mutable_spec() = spec;
  auto add = [&](const std::string& name, std::vector<int64_t> shape, float offset = 0.f) {
    proto::NamedTensor* t = s.add_tensors();
    t->set_name(name);
    int64_t n = 1;
    for (int64_t d : shape) t->add_shape(d), n *= d;
    for (int64_t i = 0; i < n; ++i) t->add_data(offset + normal(rng));
  };
  const int64_t obs = spec.obs_dim(), out = spec.action_dim();
  if (spec.feature_norm()) add("actor.input_norm.weight", {obs}, 1.f), add("actor.input_norm.bias", {obs});
  int64_t in = obs;
  for (int i = 0; i < spec.hidden_sizes_size(); ++i) {
    const int64_t h = spec.hidden_sizes(i);
    const std::string k = std::to_string(i);
    add("actor.fc" + k + ".weight", {h, in});
    add("actor.fc" + k + ".bias", {h});
    add("actor.ln" + k + ".weight", {h}, 1.f);
    add("actor.ln" + k + ".bias", {h});
    in = h;
  }
  add("actor.head.weight", {out, in});
  add("actor.head.bias", {out});
  if (!spec.discrete_actions()) add("actor.log_std", {out}, -1.f);
  return s;
}

}  // namespace pse::testing
