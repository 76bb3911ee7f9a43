#include "tests/util/messages.h"

#include <string>
#include <vector>

#include "bench/chunk_fixture.h"
#include "nn/model_spec.h"

namespace pse::testing {

proto::TrajectoryChunk ExampleChunk(uint64_t seq) {
  bench::ChunkShape shape;
  shape.steps = 5;
  shape.agents = 3;
  shape.state_dim = 12;
  shape.obs_dim = 6;
  shape.action_dim = 1;
  shape.sim_state_every = 2;
  shape.sim_state_bytes = 64;
  return bench::MakeChunk(shape, /*seed=*/seq + 11, seq);
}

proto::SampleRequest ExampleSampleRequest(uint64_t seq) {
  proto::SampleRequest request;
  request.set_learner_id("learner-0");
  request.set_request_id(seq);
  request.set_min_steps(400);
  request.set_learner_version(seq * 3);
  return request;
}

proto::SampleBatch ExampleSampleBatch(uint64_t seq) {
  proto::SampleBatch batch;
  batch.set_learner_id("learner-0");
  batch.set_request_id(seq);
  for (uint64_t i = 0; i < 3; ++i) *batch.add_chunks() = ExampleChunk(seq * 10 + i);
  batch.set_dropped_stale(seq);
  return batch;
}

proto::SymmetryEstimate ExampleSymmetryEstimate(uint64_t seq) {
  proto::SymmetryEstimate estimate;
  estimate.set_d_mean(0.9 - 0.01 * static_cast<double>(seq % 10));
  estimate.set_d_std(0.02);
  estimate.set_sample_count(100 + seq);
  for (uint32_t q = 1; q < 4; ++q) {
    auto* element = estimate.add_per_element();
    element->set_quarter_turns(q);
    element->set_d_mean(0.9);
    element->set_samples(33);
  }
  estimate.set_lambda_augment(0.85);
  estimate.set_lambda_loss(0.87);
  estimate.set_learner_iteration(seq);
  estimate.set_regime(proto::C1_PARTIAL);
  estimate.set_epsilon(0.01);
  estimate.set_delta(0.02);
  estimate.set_bound(2.9);
  estimate.set_horizon(1);
  return estimate;
}

proto::WeightsSnapshot ExampleWeights(uint64_t version, size_t bytes) {
  proto::WeightsSnapshot weights;
  weights.set_version(version);
  weights.set_algorithm(proto::MAPPO);
  weights.set_learner_iteration(version);
  auto* spec = weights.mutable_spec();
  spec->set_obs_dim(8);
  spec->set_action_dim(2);
  spec->set_num_agents(8);
  spec->add_hidden_sizes(64);
  const size_t floats = bytes / sizeof(float);
  const size_t per_tensor = floats / 2 + 1;
  for (int t = 0; t < 2; ++t) {
    auto* tensor = weights.add_tensors();
    tensor->set_name(t == 0 ? "actor.weight" : "critic.weight");
    tensor->add_shape(static_cast<int64_t>(per_tensor));
    tensor->mutable_data()->Reserve(static_cast<int>(per_tensor));
    for (size_t i = 0; i < per_tensor; ++i) {
      tensor->add_data(static_cast<float>((i * 2654435761u + version) % 1000) / 1000.f);
    }
  }
  return weights;
}

proto::WeightsSnapshot ConstantPolicyWeights(uint64_t version, int obs_dim, int action_dim, bool discrete,
                                             float head_bias) {
  proto::WeightsSnapshot s;
  *s.mutable_spec() = nn::MlpSpec(obs_dim, 18, action_dim, discrete, {8}, false);
  s.set_version(version);
  auto add = [&](const std::string& name, std::vector<int64_t> shape, float value) {
    auto* t = s.add_tensors();
    t->set_name(name);
    int64_t n = 1;
    for (int64_t d : shape) {
      t->add_shape(d);
      n *= d;
    }
    for (int64_t i = 0; i < n; ++i) t->add_data(value);
  };
  add("actor.fc0.weight", {8, obs_dim}, 0.f);
  add("actor.fc0.bias", {8}, 0.f);
  add("actor.ln0.weight", {8}, 1.f);
  add("actor.ln0.bias", {8}, 0.f);
  add("actor.head.weight", {action_dim, 8}, 0.f);
  add("actor.head.bias", {action_dim}, head_bias);
  if (!discrete) add("actor.log_std", {action_dim}, -1.f);
  return s;
}

}  // namespace pse::testing
