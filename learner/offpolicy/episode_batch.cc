#include "learner/offpolicy/episode_batch.h"

#include <algorithm>

#include "core/error.h"
#include "learner/pse/augment.h"
#include "learner/pse/copies.h"
#include "rollout/episode_check.h"

namespace pse::learner {
namespace {

// Copies `rows` row-major rows of width `cols` from `src` into m's rows from `first`.
void PutRows(const float* src, long rows, long cols, long first, Eigen::MatrixXf* m) {
  for (long r = 0; r < rows; ++r)
    for (long c = 0; c < cols; ++c) (*m)(first + r, c) = src[r * cols + c];
}

template <typename M>
M Stack(const M& a, const M& b) {
  M out(a.rows() + b.rows(), a.cols());
  out << a, b;
  return out;
}

}  // namespace

EpisodeBatch BatchFromEpisodes(const std::vector<proto::TrajectoryChunk>& episodes, const sim::TaskSpec& spec) {
  if (episodes.empty()) throw Error("batch: no episodes");
  for (const auto& e : episodes) rollout::CheckEpisode(e, spec);
  const int B = static_cast<int>(episodes.size()), N = spec.num_agents;
  const long O = spec.obs_dim, S = spec.state_dim, A = spec.action.dim;
  int T = 0;
  for (const auto& e : episodes) T = std::max(T, static_cast<int>(e.num_steps()));
  EpisodeBatch b;
  b.episodes = B;
  b.steps = T;
  b.agents = N;
  b.obs = Eigen::MatrixXf::Zero(long(B) * (T + 1) * N, O);
  b.states = Eigen::MatrixXf::Zero(long(B) * (T + 1), S);
  b.actions = Eigen::MatrixXf::Zero(long(B) * T * N, A);
  b.rewards = Eigen::VectorXf::Zero(long(B) * T);
  b.terminal = Eigen::VectorXf::Zero(long(B) * T);
  b.mask = Eigen::VectorXf::Zero(long(B) * T);
  for (int e = 0; e < B; ++e) {
    const proto::TrajectoryChunk& c = episodes[static_cast<size_t>(e)];
    const long Te = c.num_steps(), state_row = long(e) * (T + 1), step_row = long(e) * T;
    PutRows(c.states().data(), Te, S, state_row, &b.states);
    PutRows(c.next_state().data(), 1, S, state_row + Te, &b.states);
    PutRows(c.observations().data(), Te * N, O, state_row * N, &b.obs);
    PutRows(c.next_observations().data(), N, O, (state_row + Te) * N, &b.obs);
    PutRows(c.actions().data(), Te * N, A, step_row * N, &b.actions);
    for (long t = 0; t < Te; ++t) {
      b.rewards(step_row + t) = c.team_rewards(static_cast<int>(t));
      b.mask(step_row + t) = 1.f;
    }
    // A state that carries t / T makes the time limit the MDP's own end: the
    // state after it (t / T = 1) is never a state the value is trained on, and
    // bootstrapping from it let Q_tot drift without bound (navigation: to
    // +7000 within 600k steps on rewards that are all negative).
    if (c.terminal() || spec.state_has_episode_progress) b.terminal(step_row + Te - 1) = 1.f;
  }
  return b;
}

EpisodeBatch TransformEpisodes(const sim::TaskSpec& spec, const symmetry::GroupElement& g, const EpisodeBatch& b) {
  EpisodeBatch out = b;
  out.obs = TransformObservations(spec, g, b.obs);
  out.states = TransformStates(spec, g, b.states);
  out.actions = TransformActions(spec, g, b.actions);
  return out;
}

EpisodeBatch JoinEpisodes(const EpisodeBatch& a, const EpisodeBatch& b) {
  if (a.steps != b.steps || a.agents != b.agents) throw Error("batch: cannot join batches of different shapes");
  EpisodeBatch out;
  out.episodes = a.episodes + b.episodes;
  out.steps = a.steps;
  out.agents = a.agents;
  out.obs = Stack(a.obs, b.obs);
  out.states = Stack(a.states, b.states);
  out.actions = Stack(a.actions, b.actions);
  out.rewards = Stack(a.rewards, b.rewards);
  out.terminal = Stack(a.terminal, b.terminal);
  out.mask = Stack(a.mask, b.mask);
  return out;
}

EpisodeBatch BatchUnderDraw(const sim::TaskSpec& spec, const std::vector<symmetry::GroupElement>& elements,
                            const SymmetryDraw& draw, const EpisodeBatch& batch) {
  const std::vector<Copy<EpisodeBatch>> copies = MakeCopies<EpisodeBatch>(
      spec, elements, {draw}, [&](const symmetry::GroupElement& g) { return TransformEpisodes(spec, g, batch); });
  return copies.empty() ? batch : JoinEpisodes(batch, copies.front().batch);  // One draw: one copy at most.
}

}  // namespace pse::learner
