#include "bench/chunk_fixture.h"

#include <random>
#include <string>

namespace pse::bench {
namespace {

void Fill(google::protobuf::RepeatedField<float>* field, size_t n, std::mt19937_64& rng) {
  std::normal_distribution<float> normal(0.f, 1.f);
  field->Reserve(static_cast<int>(n));
  for (size_t i = 0; i < n; ++i) field->Add(normal(rng));
}

}  // namespace

proto::TrajectoryChunk MakeChunk(const ChunkShape& shape, uint64_t seed, uint64_t chunk_seq) {
  std::mt19937_64 rng(seed * 1000003u + chunk_seq);
  proto::TrajectoryChunk chunk;
  chunk.set_run_id("bench");
  chunk.set_actor_id("actor-0");
  chunk.set_chunk_seq(chunk_seq);
  chunk.set_policy_version(1);
  chunk.set_task(proto::FORMATION_CHANGE);
  chunk.set_level(0.0);
  chunk.set_env_seed(seed);
  chunk.set_num_steps(shape.steps);
  chunk.set_num_agents(shape.agents);
  chunk.set_state_dim(shape.state_dim);
  chunk.set_obs_dim(shape.obs_dim);
  chunk.set_action_dim(shape.action_dim);
  const size_t t = shape.steps, n = shape.agents;
  Fill(chunk.mutable_states(), t * shape.state_dim, rng);
  Fill(chunk.mutable_observations(), t * n * shape.obs_dim, rng);
  Fill(chunk.mutable_actions(), t * n * shape.action_dim, rng);
  Fill(chunk.mutable_log_probs(), t * n, rng);
  Fill(chunk.mutable_values(), t * n, rng);
  Fill(chunk.mutable_rewards(), t * n, rng);
  Fill(chunk.mutable_bootstrap_values(), n, rng);
  for (size_t i = 0; i < t; ++i) chunk.add_dones(i + 1 == t);
  for (uint32_t s = 0; shape.sim_state_every > 0 && s < shape.steps; s += shape.sim_state_every) {
    proto::SavedSimState* state = chunk.add_sim_states();
    state->set_step(s);
    std::string data(shape.sim_state_bytes, '\0');
    for (auto& c : data) c = static_cast<char>(rng());
    state->set_data(std::move(data));
  }
  return chunk;
}

}  // namespace pse::bench
