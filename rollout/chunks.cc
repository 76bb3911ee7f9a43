#include "rollout/chunks.h"

#include "core/error.h"

namespace pse::rollout {
namespace {

void Append(google::protobuf::RepeatedField<float>* out, const float* begin, long n) {
  out->Add(begin, begin + n);
}

}  // namespace

std::vector<proto::TrajectoryChunk> ChunksFromBatch(const RolloutBatch& b, const ChunkOrigin& origin) {
  const int T = b.steps, E = b.envs, N = b.agents;
  const long obs = b.obs.cols(), act = b.actions.cols(), state = b.states.cols();
  // Row-major copies make each row a contiguous run of floats.
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor o = b.obs, a = b.actions, s = b.states, ns = b.next_states;
  std::vector<proto::TrajectoryChunk> chunks(static_cast<size_t>(E));
  for (int e = 0; e < E; ++e) {
    proto::TrajectoryChunk& c = chunks[static_cast<size_t>(e)];
    c.set_run_id(origin.run_id);
    c.set_actor_id(origin.actor_id);
    c.set_actor_incarnation(origin.actor_incarnation);
    c.set_chunk_seq(origin.first_chunk_seq + static_cast<uint64_t>(e));
    c.set_policy_version(origin.policy_version);
    c.set_task(origin.task);
    c.set_level(origin.level);
    c.set_env_seed(origin.env_seed);
    c.set_env_index(static_cast<uint32_t>(e));
    c.set_num_steps(static_cast<uint32_t>(T));
    c.set_num_agents(static_cast<uint32_t>(N));
    c.set_state_dim(static_cast<uint32_t>(state));
    c.set_obs_dim(static_cast<uint32_t>(obs));
    c.set_action_dim(static_cast<uint32_t>(act));
    // Each field's size up front: growing them step by step took a third of the time.
    c.mutable_states()->Reserve(static_cast<int>(T * state));
    c.mutable_observations()->Reserve(static_cast<int>(T * N * obs));
    c.mutable_actions()->Reserve(static_cast<int>(T * N * act));
    c.mutable_log_probs()->Reserve(T * N);
    c.mutable_rewards()->Reserve(T * N);
    c.mutable_dones()->Reserve(T);
    for (int t = 0; t < T; ++t) {
      const int row = t * E + e;
      Append(c.mutable_states(), s.row(row).data(), state);
      Append(c.mutable_observations(), o.row(row * N).data(), N * obs);
      Append(c.mutable_actions(), a.row(row * N).data(), N * act);
      Append(c.mutable_log_probs(), b.log_probs.data() + row * N, N);
      Append(c.mutable_rewards(), b.rewards.data() + row * N, N);
      c.add_dones(b.dones(row) > 0.5f);
    }
    Append(c.mutable_next_state(), ns.row(e).data(), state);
    if (static_cast<int>(b.sim_states.size()) == E) {
      const RecordedSimState& recorded = b.sim_states[static_cast<size_t>(e)];
      proto::SavedSimState* saved = c.add_sim_states();
      saved->set_step(static_cast<uint32_t>(recorded.step));
      saved->set_data(recorded.state.SerializeAsString());
    }
  }
  return chunks;
}

RolloutBatch BatchFromChunks(const std::vector<proto::TrajectoryChunk>& chunks) {
  if (chunks.empty()) throw Error("batch: no chunks");
  const auto& first = chunks.front();
  const int T = static_cast<int>(first.num_steps()), E = static_cast<int>(chunks.size()),
            N = static_cast<int>(first.num_agents());
  const int obs = static_cast<int>(first.obs_dim()), act = static_cast<int>(first.action_dim()),
            state = static_cast<int>(first.state_dim());
  RolloutBatch b;
  b.steps = T;
  b.envs = E;
  b.agents = N;
  b.obs.resize(T * E * N, obs);
  b.actions.resize(T * E * N, act);
  b.states.resize(T * E, state);
  b.log_probs.resize(T * E * N);
  b.rewards.resize(T * E * N);
  b.dones.resize(T * E);
  b.next_states.resize(E, state);
  for (int e = 0; e < E; ++e) {
    const auto& c = chunks[static_cast<size_t>(e)];
    b.oldest_policy_version = std::min(b.oldest_policy_version.value_or(c.policy_version()), c.policy_version());
    if (static_cast<int>(c.num_steps()) != T || static_cast<int>(c.num_agents()) != N ||
        static_cast<int>(c.obs_dim()) != obs || static_cast<int>(c.action_dim()) != act ||
        static_cast<int>(c.state_dim()) != state || c.next_state_size() != state ||
        c.states_size() != T * state || c.observations_size() != T * N * obs || c.actions_size() != T * N * act ||
        c.rewards_size() != T * N || c.log_probs_size() != T * N || c.dones_size() != T) {
      throw Error("batch: chunk " + std::to_string(e) + " (actor " + c.actor_id() + ", seq " +
                  std::to_string(c.chunk_seq()) + ") does not match the first chunk's sizes");
    }
    for (int t = 0; t < T; ++t) {
      const int row = t * E + e;
      for (int k = 0; k < state; ++k) b.states(row, k) = c.states(t * state + k);
      for (int i = 0; i < N; ++i) {
        for (int k = 0; k < obs; ++k) b.obs(row * N + i, k) = c.observations((t * N + i) * obs + k);
        for (int k = 0; k < act; ++k) b.actions(row * N + i, k) = c.actions((t * N + i) * act + k);
        b.log_probs(row * N + i) = c.log_probs(t * N + i);
        b.rewards(row * N + i) = c.rewards(t * N + i);
      }
      b.dones(row) = c.dones(t) ? 1.f : 0.f;
    }
    for (int k = 0; k < state; ++k) b.next_states(e, k) = c.next_state(k);
  }
  return b;
}

}  // namespace pse::rollout
