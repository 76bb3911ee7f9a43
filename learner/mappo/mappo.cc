#include "learner/mappo/mappo.h"

#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/worker_thread.h"
#include "learner/flat_adam.h"
#include "learner/mappo/gae.h"
#include "learner/learner_group.h"
#include "learner/mappo/ppo_terms.h"
#include "learner/pse/augment.h"
#include "learner/pse/consistency.h"
#include "learner/pse/copies.h"
#include "learner/pse/element_draw.h"
#include "learner/tensors.h"
#include "nn/model_spec.h"
#include "nn/networks.h"

namespace pse::learner {

void SetLearnerThreads(int threads) {
  threads = std::max(1, threads);
  torch::set_num_threads(threads);
  // LibTorch's matrix products go to the system BLAS. Debian's OpenBLAS keeps
  // its own pool (one thread per core) whose idle workers spin in
  // sched_yield: on 2 cores that took 40 % of the CPU and slowed a second
  // process beside it by a third. torch::set_num_threads does not reach it.
  using SetBlasThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetBlasThreads>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(threads);
}

proto::ModelSpec MakeModelSpec(const proto::ExperimentConfig& config, const sim::TaskSpec& spec) {
  const bool discrete = spec.action.num_actions > 0;
  std::vector<int> hidden(config.mappo().hidden_sizes().begin(), config.mappo().hidden_sizes().end());
  if (hidden.empty()) hidden = {64, 64};
  proto::ModelSpec m = nn::MlpSpec(spec.obs_dim, spec.state_dim, discrete ? spec.action.num_actions : spec.action.dim,
                                   discrete, hidden, config.mappo().use_feature_norm(),
                                   config.mappo().activation() == proto::MappoConfig::TANH ? "tanh" : "relu");
  m.set_num_agents(static_cast<uint32_t>(spec.num_agents));
  m.set_obs_slots(spec.obs_layout.Signature());
  if (config.mappo().network() != proto::MLP) {
    if (spec.obs_layout.image_side <= 0) {
      throw Error("learner: the " + proto::Network_Name(config.mappo().network()) +
                  " network needs image observations (task wildlife), not " + spec.name);
    }
    m.set_network(config.mappo().network());
    m.set_image_side(static_cast<uint32_t>(spec.obs_layout.image_side));
    m.clear_hidden_sizes();
    // The sizes in full, so a snapshot rebuilds its network whatever the defaults become.
    *m.mutable_graph() = nn::CompleteGraphConfig(config.mappo().graph());
  }
  return m;
}

namespace {

// One minibatch's rows: its states, and every agent of each.
struct Rows {
  torch::Tensor states, agents;
  int64_t ns = 0, na = 0;
  double share = 1;  // Of the whole minibatch (all ranks') this rank holds.
};

}  // namespace

struct MappoLearner::Impl {
  proto::MappoConfig cfg;
  sim::TaskSpec spec;
  proto::ModelSpec model;
  nn::Actor actor{nullptr};
  nn::Critic critic{nullptr};
  std::unique_ptr<torch::optim::Adam> actor_opt, critic_opt;
  ValueNormalizer value_norm;
  ValueNormalizer reward_norm;  // Only its standard deviation is used (rewards are scaled, not shifted).
  LearnerGroup* group = nullptr;  // Data-parallel ranks; not owned.
  uint64_t iteration = 0;
  bool discrete = true;
  std::vector<symmetry::GroupElement> elements;  // Non-identity, spatial part only.
  DrawParams draw;                               // How an iteration picks its elements.
  std::unique_ptr<WorkerThread> critic_lane;     // mappo.critic_thread: the critic's passes run here.
  bool in_place = false;                         // symmetry.augment: IN_PLACE.
  bool copy_anchor = false;                      // symmetry.copy_anchor: COPY.
  double in_place_lr_scale = 1.0;                // symmetry.in_place_lr_scale (1 unless IN_PLACE).
  size_t join_at_most = 0;                       // symmetry.join_at_most (0 unless IN_PLACE).

  torch::Tensor LogProb(const torch::Tensor& out, const torch::Tensor& actions) {
    return discrete ? CategoricalLogProb(out, actions.view({-1})) : GaussianLogProb(out, actor->log_std(), actions);
  }
  torch::Tensor Entropy(const torch::Tensor& out) {
    return discrete ? CategoricalEntropy(out).mean() : GaussianEntropy(actor->log_std());
  }

  // Why a batch cannot be trained on (another task's shapes, NaN), or "".
  std::string BatchFault(const rollout::RolloutBatch& b) const;

  // What the losses are computed against: per-agent return targets (the
  // critic's units: normalised with use_value_norm), advantages (GAE, return
  // units), and the critic's own outputs on the batch's states before the
  // update. Updates the reward and value normalisers with the batch's
  // statistics (over every rank's data with a `group`).
  struct Targets {
    Eigen::VectorXf returns, advantages, old_values;
  };
  Targets ComputeTargets(const rollout::RolloutBatch& b, LearnerGroup* group);

  // The batch under one drawn element: what that copy's PPO terms (when it
  // augments) and consistency terms are computed on.
  struct CopyTensors {
    torch::Tensor obs, states, actions;
    torch::Tensor old_v;  // Augmenting: the copy's value-clip anchor, the old critic on g·s (not on s).
    torch::Tensor old_logp;  // Augmenting with copy_anchor COPY: π_old(g·a | g·o); else undefined.
  };
  using BatchCopy = Copy<CopyTensors>;
  // This update's copies: one per element `params` draws that transforms, in draw order.
  std::vector<BatchCopy> MakeCopies(const rollout::RolloutBatch& b, const symmetry::Lambdas& lambdas,
                                    const DrawParams& params, std::mt19937_64& rng, int forced_element);
  // symmetry.join_at_most: this update joins its copies instead of replacing
  // samples in place (at least one, at most join_at_most elements in C1).
  bool JoinsInstead(const symmetry::Lambdas& lambdas) const;

  // What every minibatch's two passes read: the batch, its targets and its
  // copies, as tensors (read-only: both threads use them).
  struct UpdateInputs {
    torch::Tensor obs, actions, states;
    torch::Tensor old_logp, advantages;  // PPO's anchor and the advantages it weights (standardised).
    torch::Tensor returns, old_values;   // The value loss's targets and clip anchor.
    std::vector<BatchCopy> copies;
    std::vector<SymmetryDraw> draws;  // The copies' draws, for the consistency terms.
    int augmenting = 0;               // Copies that join the PPO terms.
    int agents = 1;
    // symmetry.augment IN_PLACE: every tensor above holds the batch and then
    // its copy under each element with λ1_g > 0, `states_per_slot` state rows each;
    // slot[k + 1] is element k's block (slot[0] = 0, the batch itself).
    std::vector<int64_t> slot;
    int64_t states_per_slot = 0;
  };
  UpdateInputs MakeInputs(const rollout::RolloutBatch& b, const Targets& targets, const Eigen::VectorXf& advantages,
                          std::vector<BatchCopy> copies);
  // IN_PLACE: MakeInputs without copies, then each augmenting element's copy
  // stacked under the batch, with the batch's own advantages, targets and
  // value anchors: under the invariance the copy stands for, V(g·s) = V(s)
  // (the old critic on g·s would cost a fifth of the critic's update on
  // navigation). Old log-probabilities as copy_anchor says.
  UpdateInputs MakeInPlaceInputs(const rollout::RolloutBatch& b, const Targets& targets,
                                 const Eigen::VectorXf& advantages, const symmetry::Lambdas& lambdas);

  // The actor's half of a minibatch: one pass over [o; each copy], the PPO
  // terms of the original and the augmenting copies, the policy consistency;
  // backward into the actor's gradients (scaled by the rows' share with a group).
  struct ActorTerms {
    double policy_loss = 0, entropy = 0, consistency = 0, approx_kl = 0, clip_fraction = 0;
    // The terms of a minibatch whose rows this pass held `weight` of, `rest` the other part's.
    ActorTerms MixedWith(const ActorTerms& rest, double weight) const;
  };
  ActorTerms ActorPass(const UpdateInputs& in, const Rows& r, bool shared);
  // The critic's half: one pass over [s; each copy], the clipped value loss of
  // the original and the augmenting copies, the value consistency; backward
  // into the critic's gradients.
  struct CriticTerms {
    double value_loss = 0, consistency = 0;
  };
  CriticTerms CriticPass(const UpdateInputs& in, const Rows& r, bool shared);

  // Each network's step: its gradients clipped, then Adam; a step whose
  // gradient is not finite (a loss that overflowed) is skipped and counted,
  // so the weights stay finite and the next minibatch starts from them.
  void StepActor() { skipped_steps += ClippedStep(actor->parameters(), *actor_opt) ? 0 : 1; }
  void StepCritic() { skipped_critic_steps += ClippedStep(critic->parameters(), *critic_opt) ? 0 : 1; }
  bool ClippedStep(const std::vector<torch::Tensor>& parameters, torch::optim::Adam& optimiser) const {
    if (!std::isfinite(torch::nn::utils::clip_grad_norm_(parameters, cfg.max_grad_norm()))) return false;
    optimiser.step();
    return true;
  }
  // Steps skipped since the last Update or Imitate began (the critic's apart:
  // it steps on its own thread).
  int skipped_steps = 0, skipped_critic_steps = 0;
  int TakeSkippedSteps() {
    const int n = skipped_steps + skipped_critic_steps;
    skipped_steps = skipped_critic_steps = 0;
    return n;
  }
};

std::string MappoLearner::Impl::BatchFault(const rollout::RolloutBatch& b) const {
  const int S = b.steps * b.envs;
  if (b.obs.rows() != S * b.agents || b.obs.cols() != spec.obs_dim || b.states.cols() != spec.state_dim ||
      b.actions.rows() != b.obs.rows() || b.log_probs.size() != b.obs.rows() || b.rewards.size() != b.obs.rows() ||
      b.next_states.cols() != spec.state_dim) {
    return "learner: batch shapes do not match the task";
  }
  if (!b.obs.allFinite() || !b.states.allFinite() || !b.actions.allFinite() || !b.log_probs.allFinite() ||
      !b.rewards.allFinite() || !b.next_states.allFinite()) {
    return "learner: batch holds NaN or infinite values";
  }
  return "";
}

MappoLearner::Impl::Targets MappoLearner::Impl::ComputeTargets(const rollout::RolloutBatch& b, LearnerGroup* group) {
  const int T = b.steps, E = b.envs, N = b.agents, S = T * E;
  // A batch statistic's moments: over this batch, or over every rank's.
  auto moments = [group](const Eigen::VectorXf& x) {
    const Eigen::VectorXd d = x.cast<double>();
    return group->GlobalMoments(d.data(), d.size());
  };
  const bool normalise_values = cfg.use_value_norm();
  // Values of every state and of the states after the rollout, in return units.
  Eigen::VectorXf state_values, next_values;
  {
    torch::NoGradGuard no_grad;
    state_values = ToVector(critic(ToTensor(b.states)));
    next_values = ToVector(critic(ToTensor(b.next_states)));
  }
  Targets t;
  t.old_values = state_values;  // The critic's own (normalised) outputs.
  if (normalise_values) {
    state_values = value_norm.Denormalize(state_values);
    next_values = value_norm.Denormalize(next_values);
  }
  // The centralised critic gives one value per state; every agent uses it.
  Eigen::VectorXf agent_values(S * N), agent_next(E * N);
  for (int r = 0; r < S * N; ++r) agent_values(r) = state_values(r / N);
  for (int r = 0; r < E * N; ++r) agent_next(r) = next_values(r / N);
  Eigen::VectorXf rewards = b.rewards;
  if (cfg.use_reward_norm()) {
    if (group != nullptr) {
      const LearnerGroup::Moments r = moments(rewards);
      reward_norm.UpdateMoments(r.mean, r.mean_sq);
    } else {
      reward_norm.Update(rewards);
    }
    rewards /= static_cast<float>(reward_norm.stddev());
  }
  t.advantages = ComputeGae(rewards, agent_values, b.dones, agent_next, T, E, N, cfg.gamma(), cfg.gae_lambda());
  t.returns = t.advantages + agent_values;
  if (normalise_values) {
    if (group != nullptr) {
      const LearnerGroup::Moments r = moments(t.returns);
      value_norm.UpdateMoments(r.mean, r.mean_sq);
    } else {
      value_norm.Update(t.returns);
    }
    t.returns = value_norm.Normalize(t.returns);
  }
  return t;
}

MappoLearner::MappoLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec)
    : impl_(std::make_unique<Impl>()) {
  if (config.algorithm() != proto::MAPPO) throw Error("learner: MappoLearner runs MAPPO only (QMIX, MADDPG: MakeOffPolicyLearner)");
  Impl& m = *impl_;
  m.cfg = config.mappo();
  m.spec = spec;
  m.model = MakeModelSpec(config, spec);
  m.discrete = m.model.discrete_actions();
  // The se variant keeps the paper's rotations; pse may use the dihedral group.
  m.elements = LearnerElements(config);
  m.draw = DrawParamsFromConfig(config);
  m.in_place = config.symmetry().augment() == proto::SymmetryConfig::IN_PLACE;
  m.in_place_lr_scale = m.in_place ? config.symmetry().in_place_lr_scale() : 1.0;
  m.join_at_most = m.in_place ? config.symmetry().join_at_most() : 0;
  m.copy_anchor = config.symmetry().copy_anchor() == proto::SymmetryConfig::COPY;
  torch::manual_seed(config.seed());  // Orthogonal initialisation.
  m.actor = nn::Actor(m.model);
  m.critic = nn::Critic(m.model);
  if (!m.discrete && m.cfg.action_std() > 0) {  // Held: Adam skips a parameter without a gradient.
    torch::NoGradGuard no_grad;
    m.actor->log_std().fill_(std::log(m.cfg.action_std()));
    m.actor->log_std().set_requires_grad(false);
  }
  m.actor_opt = std::make_unique<FlatAdam>(m.actor->parameters(),
                                           torch::optim::AdamOptions(m.cfg.actor_lr()).eps(m.cfg.adam_eps()));
  m.critic_opt = std::make_unique<FlatAdam>(m.critic->parameters(),
                                            torch::optim::AdamOptions(m.cfg.critic_lr()).eps(m.cfg.adam_eps()));
  // LibTorch's intra-op thread count (SetLearnerThreads, before this) is per
  // thread under OpenMP; ATen sets each new thread's on its first operation.
  if (m.cfg.critic_thread()) m.critic_lane = std::make_unique<WorkerThread>();
}

MappoLearner::~MappoLearner() = default;

void MappoLearner::set_group(LearnerGroup* group) { impl_->group = group; }

uint64_t MappoLearner::iteration() const { return impl_->iteration; }

const std::vector<symmetry::GroupElement>& MappoLearner::elements() const { return impl_->elements; }

namespace {

// Throws pse::Error, on every rank alike, if any rank's batch has a `fault`
// (this one's or another's) or the ranks' batches differ in steps or envs
// (the minibatch layout relies on equal shares): one small collective, so a
// NaN on one rank skips the update everywhere instead of leaving the others
// waiting in the next collective until the group breaks.
void CheckRanksAgree(const rollout::RolloutBatch& b, const std::string& fault, LearnerGroup* group) {
  if (group == nullptr) {
    if (!fault.empty()) throw Error(fault);
    return;
  }
  const int64_t n = group->size();
  torch::Tensor votes = torch::tensor({int64_t{b.steps}, int64_t{b.envs}, int64_t{fault.empty() ? 0 : 1}});
  group->Sum(votes);
  if (!fault.empty()) throw Error(fault);
  if (votes[2].item<int64_t>() > 0) throw Error("learner: another rank's batch was refused; every rank skips it");
  if (votes[0].item<int64_t>() != n * b.steps || votes[1].item<int64_t>() != n * b.envs) {
    throw Error("learner: the ranks' batches differ in shape (each rank needs the same steps and envs)");
  }
}

// Advantages standardised over this batch, or over every rank's.
Eigen::VectorXf StandardisedAdvantages(const Eigen::VectorXf& adv, LearnerGroup* group) {
  float adv_mean = adv.mean();
  float adv_std = std::sqrt((adv.array() - adv_mean).square().mean());
  if (group != nullptr) {
    const Eigen::VectorXd d = adv.cast<double>();
    const LearnerGroup::Moments a = group->GlobalMoments(d.data(), d.size());
    adv_mean = static_cast<float>(a.mean);
    adv_std = static_cast<float>(std::sqrt(std::max(0.0, a.mean_sq - a.mean * a.mean)));
  }
  return (adv.array() - adv_mean) / (adv_std + 1e-5f);
}

// A minibatch's agent rows in two parts, for mappo.actor_rows_on_critic_thread:
// `here` on the actor's thread and `there` (about the last `share` of them,
// whole states of `agents` rows each: the graph networks take a team at a
// time) on the critic's, each with its share of the whole so that the parts'
// losses sum to the minibatch's. Share 0 leaves `rows` whole and `there` empty.
// Both parts backward into the actor's gradients at once: LibTorch
// accumulates a leaf's gradient under a lock, and two parts added into a
// zeroed gradient give the same bits in either order, so a split update is
// deterministic (though not the one-thread update's bits: its sums run in
// another order).
struct ActorRowSplit {
  Rows here, there;
  double here_weight = 1;  // here.na / rows.na.
};

ActorRowSplit SplitActorRows(const Rows& rows, double share, int agents) {
  ActorRowSplit split{rows, {}, 1};
  const int64_t there = std::llround(share * static_cast<double>(rows.na / agents)) * agents;
  if (rows.na == 0 || there <= 0 || there >= rows.na) return split;
  split.here_weight = static_cast<double>(rows.na - there) / static_cast<double>(rows.na);
  split.here.na = rows.na - there;
  split.here.agents = rows.agents.narrow(0, 0, split.here.na);
  split.here.share = rows.share * split.here_weight;
  split.there.na = there;
  split.there.agents = rows.agents.narrow(0, split.here.na, there);
  split.there.share = rows.share * (1 - split.here_weight);
  return split;
}

// Minibatch `mb` of `minibatches` over `order`, a permutation of every
// rank's states (S_all = T·E_all): the rows this rank (holding envs
// rank·E … rank·E + E − 1 of E_all) has of it, with N agents per state.
Rows MinibatchRows(const std::vector<int64_t>& order, int mb, int minibatches, int rank, int E, int64_t E_all, int N) {
  const int64_t S_all = static_cast<int64_t>(order.size());
  const int64_t begin = mb * S_all / minibatches, end = (mb + 1) * S_all / minibatches;
  std::vector<int64_t> state_rows, agent_rows;
  for (int64_t k = begin; k < end; ++k) {
    const int64_t global = order[static_cast<size_t>(k)], env = global % E_all - int64_t{rank} * E;
    if (env >= 0 && env < E) state_rows.push_back(global / E_all * E + env);  // This rank's row.
  }
  for (int64_t s : state_rows)
    for (int i = 0; i < N; ++i) agent_rows.push_back(s * N + i);
  Rows rows;
  rows.ns = static_cast<int64_t>(state_rows.size());
  rows.na = static_cast<int64_t>(agent_rows.size());
  rows.share = static_cast<double>(rows.ns) / static_cast<double>(end - begin);
  if (rows.ns > 0) {
    rows.states = torch::tensor(state_rows, torch::kLong);
    rows.agents = torch::tensor(agent_rows, torch::kLong);
  }
  return rows;
}

// symmetry.augment IN_PLACE: `rows` moved to the blocks of the copies that
// stand in for their states. `picks` (DrawSampleElements) is indexed by
// every rank's state (as `order`), `slot` and `states_per_slot` as in UpdateInputs.
Rows InPlaceRows(Rows rows, const std::vector<int>& picks, const std::vector<int64_t>& slot, int64_t states_per_slot,
                 int rank, int E, int64_t E_all, int N) {
  if (rows.ns == 0) return rows;
  rows.states = rows.states.clone();
  rows.agents = rows.agents.clone();
  int64_t* state = rows.states.data_ptr<int64_t>();
  int64_t* agent = rows.agents.data_ptr<int64_t>();
  for (int64_t i = 0; i < rows.ns; ++i) {
    const int64_t local = state[i], global = local / E * E_all + int64_t{rank} * E + local % E;
    const int64_t block = slot.at(static_cast<size_t>(picks.at(static_cast<size_t>(global)))) * states_per_slot;
    state[i] += block;
    for (int a = 0; a < N; ++a) agent[i * N + a] += block * N;
  }
  return rows;
}

// Sets every parameter group's learning rate of an Adam optimiser.
void SetLearningRate(torch::optim::Adam& optimiser, double lr) {
  for (auto& group : optimiser.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

// Overrides the actor's and critic's learning rates for one call; mappo's own
// again when it goes, however the call ends (so a checkpoint keeps the config's).
class RateOverride {
 public:
  RateOverride(torch::optim::Adam& actor, torch::optim::Adam& critic, const proto::MappoConfig& cfg)
      : actor_(actor), critic_(critic), cfg_(cfg) {}
  ~RateOverride() { Scale(1.0); }
  RateOverride(const RateOverride&) = delete;
  RateOverride& operator=(const RateOverride&) = delete;

  // mappo's rates × `scale`.
  void Scale(double scale) {
    SetLearningRate(actor_, cfg_.actor_lr() * scale);
    SetLearningRate(critic_, cfg_.critic_lr() * scale);
  }
  // `lr` for both.
  void Both(double lr) {
    SetLearningRate(actor_, lr);
    SetLearningRate(critic_, lr);
  }

 private:
  torch::optim::Adam& actor_;
  torch::optim::Adam& critic_;
  const proto::MappoConfig& cfg_;
};

}  // namespace

std::vector<MappoLearner::Impl::BatchCopy> MappoLearner::Impl::MakeCopies(const rollout::RolloutBatch& b,
                                                                          const symmetry::Lambdas& lambdas,
                                                                          const DrawParams& params,
                                                                          std::mt19937_64& rng, int forced_element) {
  std::vector<BatchCopy> copies = learner::MakeCopies<CopyTensors>(
      spec, elements, DrawSymmetries(elements, lambdas, params, rng, forced_element),
      [&](const symmetry::GroupElement& g) {
        return CopyTensors{ToTensor(TransformObservations(spec, g, b.obs)), ToTensor(TransformStates(spec, g, b.states)),
                           ToTensor(TransformActions(spec, g, b.actions)), {}, {}};
      });
  torch::NoGradGuard no_grad;
  for (BatchCopy& c : copies) {
    if (!c.draw.augment) continue;
    c.batch.old_v = critic(c.batch.states).view({-1});
    if (copy_anchor) c.batch.old_logp = LogProb(actor(c.batch.obs), c.batch.actions);
  }
  return copies;
}

bool MappoLearner::Impl::JoinsInstead(const symmetry::Lambdas& lambdas) const {
  if (join_at_most == 0) return false;  // Always 0 unless IN_PLACE (the constructor).
  size_t in_c1 = 0;
  for (size_t k = 0; k < elements.size(); ++k) in_c1 += lambdas.AugmentFor(k) > 0 ? 1 : 0;
  return in_c1 > 0 && in_c1 <= join_at_most;
}

MappoLearner::Impl::UpdateInputs MappoLearner::Impl::MakeInputs(const rollout::RolloutBatch& b, const Targets& targets,
                                                                const Eigen::VectorXf& advantages,
                                                                std::vector<BatchCopy> copies) {
  UpdateInputs in;
  in.obs = ToTensor(b.obs);
  in.actions = ToTensor(b.actions);
  in.states = ToTensor(b.states);
  in.old_logp = ToTensor(b.log_probs);
  in.advantages = ToTensor(advantages);
  // Lagged data (decoupled PPO): clip against the policy at this update's
  // start, and weight each sample by how much likelier that policy finds its
  // action than the actor's policy did.
  const bool lagged = b.oldest_policy_version && *b.oldest_policy_version < iteration;
  if (lagged && cfg.max_behaviour_weight() > 0) {
    torch::NoGradGuard no_grad;
    const torch::Tensor proximal = LogProb(actor(in.obs), in.actions);
    in.advantages = in.advantages * BehaviourWeights(proximal, in.old_logp, cfg.max_behaviour_weight());
    in.old_logp = proximal;
  }
  in.returns = ToTensor(targets.returns);
  in.old_values = ToTensor(targets.old_values);
  in.draws = DrawsOf(copies);
  in.augmenting = AugmentingCopies(copies);
  in.copies = std::move(copies);
  in.agents = b.agents;
  return in;
}

MappoLearner::Impl::UpdateInputs MappoLearner::Impl::MakeInPlaceInputs(const rollout::RolloutBatch& b,
                                                                       const Targets& targets,
                                                                       const Eigen::VectorXf& advantages,
                                                                       const symmetry::Lambdas& lambdas) {
  UpdateInputs in = MakeInputs(b, targets, advantages, {});
  in.slot.assign(elements.size() + 1, 0);
  std::vector<torch::Tensor> obs{in.obs}, states{in.states}, actions{in.actions};
  for (size_t k = 0; k < elements.size(); ++k) {
    if (!(lambdas.AugmentFor(k) > 0)) continue;
    const symmetry::GroupElement& g = elements[k];
    in.slot[k + 1] = static_cast<int64_t>(obs.size());
    obs.push_back(ToTensor(TransformObservations(spec, g, b.obs)));
    states.push_back(ToTensor(TransformStates(spec, g, b.states)));
    actions.push_back(ToTensor(TransformActions(spec, g, b.actions)));
  }
  in.states_per_slot = in.states.size(0);
  const int64_t slots = static_cast<int64_t>(obs.size());
  if (slots == 1) return in;
  in.obs = torch::cat(obs);
  in.states = torch::cat(states);
  in.actions = torch::cat(actions);
  in.old_values = in.old_values.repeat({slots});
  in.advantages = in.advantages.repeat({slots});
  if (copy_anchor) {
    torch::NoGradGuard no_grad;
    const int64_t na = in.states_per_slot * b.agents;
    in.old_logp = torch::cat({in.old_logp, LogProb(actor(in.obs.narrow(0, na, (slots - 1) * na)),
                                                   in.actions.narrow(0, na, (slots - 1) * na))});
  } else {
    in.old_logp = in.old_logp.repeat({slots});
  }
  in.returns = in.returns.repeat({slots});
  return in;
}

namespace {

torch::Tensor Joined(const std::vector<torch::Tensor>& parts) { return parts.size() > 1 ? torch::cat(parts) : parts[0]; }

// Copy k's rows of a pass over [original; each copy], `rows` rows each.
torch::Tensor CopyRows(const torch::Tensor& x, size_t k, int64_t rows) {
  return x.narrow(0, rows * static_cast<int64_t>(k + 1), rows);
}

}  // namespace

MappoLearner::Impl::ActorTerms MappoLearner::Impl::ActorPass(const UpdateInputs& in, const Rows& r, bool shared) {
  const torch::Tensor& ai = r.agents;
  const int64_t na = r.na;
  std::vector<torch::Tensor> obs_parts{in.obs.index_select(0, ai)};
  for (const BatchCopy& c : in.copies) obs_parts.push_back(c.batch.obs.index_select(0, ai));
  const torch::Tensor out = actor(Joined(obs_parts));
  const torch::Tensor out_o = out.narrow(0, 0, na);
  const torch::Tensor mb_old_logp = in.old_logp.index_select(0, ai), mb_adv = in.advantages.index_select(0, ai);
  std::vector<torch::Tensor> logps{LogProb(out_o, in.actions.index_select(0, ai))}, old_logps{mb_old_logp};
  std::vector<torch::Tensor> advs{mb_adv};
  torch::Tensor entropy = Entropy(out_o);
  for (size_t k = 0; k < in.copies.size(); ++k) {
    const BatchCopy& c = in.copies[k];
    if (!c.draw.augment) continue;
    // Augmented ratio π(g·a | g·o) / π_old(a | o) with the original advantage (supplement Eq. 5;
    // copy_anchor COPY: / π_old(g·a | g·o)).
    const torch::Tensor out_g = CopyRows(out, k, na);
    logps.push_back(LogProb(out_g, c.batch.actions.index_select(0, ai)));
    old_logps.push_back(c.batch.old_logp.defined() ? c.batch.old_logp.index_select(0, ai) : mb_old_logp);
    advs.push_back(mb_adv);
    entropy = entropy + Entropy(out_g);
  }
  const torch::Tensor logp = Joined(logps), all_old_logp = Joined(old_logps);
  if (in.augmenting > 0) entropy = (1.0 / (1 + in.augmenting)) * entropy;
  const torch::Tensor ratio = torch::exp(logp - all_old_logp);
  const torch::Tensor policy_loss = ClippedSurrogateLoss(ratio, Joined(advs), cfg.clip_param());
  torch::Tensor loss = policy_loss - cfg.entropy_coef() * entropy;
  const torch::Tensor s_pi = AddConsistencyTerms(&loss, in.draws, [&](size_t k) {
    const BatchCopy& c = in.copies[k];
    const torch::Tensor out_g = CopyRows(out, k, na);
    return discrete ? CategoricalConsistency(out_g, out_o, c.carry.action_map())
                    : GaussianConsistency(out_g, c.carry(out_o), actor->log_std());
  });
  if (shared) loss = loss * r.share;
  loss.backward();

  torch::NoGradGuard no_grad;
  ActorTerms t;
  t.policy_loss = policy_loss.item<double>();
  t.entropy = entropy.item<double>();
  if (s_pi.defined()) t.consistency = s_pi.item<double>();
  t.approx_kl = (all_old_logp - logp).mean().item<double>();
  t.clip_fraction = ((ratio - 1.0).abs() > cfg.clip_param()).to(torch::kFloat32).mean().item<double>();
  return t;
}

MappoLearner::Impl::ActorTerms MappoLearner::Impl::ActorTerms::MixedWith(const ActorTerms& rest, double weight) const {
  const auto mix = [&](double mine, double theirs) { return weight * mine + (1 - weight) * theirs; };
  return {mix(policy_loss, rest.policy_loss), mix(entropy, rest.entropy), mix(consistency, rest.consistency),
          mix(approx_kl, rest.approx_kl), mix(clip_fraction, rest.clip_fraction)};
}

MappoLearner::Impl::CriticTerms MappoLearner::Impl::CriticPass(const UpdateInputs& in, const Rows& r, bool shared) {
  const torch::Tensor &si = r.states, &ai = r.agents;
  const int64_t ns = r.ns, N = in.agents;
  std::vector<torch::Tensor> state_parts{in.states.index_select(0, si)};
  for (const BatchCopy& c : in.copies) state_parts.push_back(c.batch.states.index_select(0, si));
  const torch::Tensor values = critic(Joined(state_parts)).view({-1});
  const torch::Tensor v_o = values.narrow(0, 0, ns);
  // Per-agent targets against the per-state value: repeat each value N times.
  const torch::Tensor mb_ret = in.returns.index_select(0, ai);
  std::vector<torch::Tensor> rets{mb_ret}, vs{v_o.repeat_interleave(N)};
  std::vector<torch::Tensor> old_vs{in.old_values.index_select(0, si).repeat_interleave(N)};
  for (size_t k = 0; k < in.copies.size(); ++k) {
    const BatchCopy& c = in.copies[k];
    if (!c.draw.augment) continue;
    rets.push_back(mb_ret);
    vs.push_back(CopyRows(values, k, ns).repeat_interleave(N));
    old_vs.push_back(c.batch.old_v.index_select(0, si).repeat_interleave(N));
  }
  const torch::Tensor value_loss =
      ClippedValueLoss(Joined(vs), Joined(old_vs), Joined(rets), cfg.value_clip_param(), cfg.huber_delta());
  torch::Tensor loss = cfg.value_loss_coef() * value_loss;
  const torch::Tensor s_v =
      AddConsistencyTerms(&loss, in.draws, [&](size_t k) { return ValueConsistency(v_o, CopyRows(values, k, ns)); });
  if (shared) loss = loss * r.share;
  loss.backward();

  torch::NoGradGuard no_grad;
  CriticTerms t;
  t.value_loss = value_loss.item<double>();
  if (s_v.defined()) t.consistency = s_v.item<double>();
  return t;
}

void MappoLearner::CheckBatch(const rollout::RolloutBatch& b) const {
  if (const std::string fault = impl_->BatchFault(b); !fault.empty()) throw Error(fault);
}

UpdateStats MappoLearner::Update(const rollout::RolloutBatch& b, const symmetry::Lambdas& lambdas, std::mt19937_64& rng) {
  Impl& m = *impl_;
  const int T = b.steps, E = b.envs, N = b.agents, S = T * E;
  LearnerGroup* group = m.group != nullptr && m.group->distributed() ? m.group : nullptr;
  CheckRanksAgree(b, m.BatchFault(b), group);
  m.TakeSkippedSteps();  // Counted per call.
  // Targets, then the symmetry of this iteration: the elements drawn, each
  // with its augmentation decision and consistency weight, and the batch under each.
  const Impl::Targets targets = m.ComputeTargets(b, group);
  const Eigen::VectorXf advantages = StandardisedAdvantages(targets.advantages, group);
  // symmetry.join_at_most: with few elements in C1, every one of them joins
  // (by λ, as pse-d4's copies: copies 0), at mappo's rates.
  const bool joins_instead = m.JoinsInstead(lambdas);
  const DrawParams joined_draw{/*by_lambda=*/true, /*copies=*/0};
  const Impl::UpdateInputs in =
      m.in_place && !joins_instead
          ? m.MakeInPlaceInputs(b, targets, advantages, lambdas)
          : m.MakeInputs(b, targets, advantages,
                         m.MakeCopies(b, lambdas, joins_instead ? joined_draw : m.draw, rng, forced_element_));
  const bool in_place = in.states_per_slot > 0 && in.states.size(0) > in.states_per_slot;
  int64_t replaced = 0;  // IN_PLACE: samples (states × epochs) a copy stood in for.

  // Minibatches over states (env steps), each with all of its agents. With
  // several ranks the permutation is over the whole batch's states (every
  // rank draws the same one) and each rank trains on the rows it holds,
  // weighted by its share, so the summed gradients are the whole minibatch's.
  const int ranks = group != nullptr ? group->size() : 1, rank = group != nullptr ? group->rank() : 0;
  const int64_t S_all = int64_t{S} * ranks, E_all = int64_t{E} * ranks;
  std::vector<int64_t> order(static_cast<size_t>(S_all));
  const int minibatches = static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(m.cfg.num_minibatches(), S_all)));
  std::vector<torch::Tensor> parameters = m.actor->parameters();
  for (const torch::Tensor& p : m.critic->parameters()) parameters.push_back(p);
  const bool shared = group != nullptr;
  UpdateStats stats;
  // Both halves finish before either network steps (with several ranks the
  // gradients are summed between), so a pass that throws leaves both as they were.
  int updates = 0;
  // symmetry.in_place_lr_scale: larger steps the more of the orbit the copies
  // draw from (λ1's mean over the elements), mappo's rates without copies.
  RateOverride rates(*m.actor_opt, *m.critic_opt, m.cfg);
  if (m.in_place_lr_scale != 1.0 && !joins_instead) rates.Scale(1.0 + (m.in_place_lr_scale - 1.0) * lambdas.augment);
  for (uint32_t epoch = 0; epoch < m.cfg.ppo_epochs(); ++epoch) {
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    // IN_PLACE: which copy stands in for each state this epoch (the same on every rank).
    std::vector<int> picks;
    if (in_place) {
      picks = DrawSampleElements(lambdas, m.elements.size(), S_all, rng);
      replaced += std::count_if(picks.begin(), picks.end(), [](int p) { return p != 0; });
    }
    for (int mb = 0; mb < minibatches; ++mb) {
      Rows rows = MinibatchRows(order, mb, minibatches, rank, E, E_all, N);
      if (in_place) rows = InPlaceRows(std::move(rows), picks, in.slot, in.states_per_slot, rank, E, E_all, N);
      Impl::ActorTerms actor_terms, lane_actor_terms;
      Impl::CriticTerms critic_terms;
      WorkerThread* lane = m.critic_lane.get();
      const ActorRowSplit split = SplitActorRows(rows, lane != nullptr ? m.cfg.actor_rows_on_critic_thread() : 0, N);
      const bool split_rows = split.there.na > 0;
      m.critic_opt->zero_grad();
      m.actor_opt->zero_grad();
      RunSideBySide(
          lane,
          [&] {
            if (rows.ns > 0) critic_terms = m.CriticPass(in, rows, shared);
            if (split_rows) lane_actor_terms = m.ActorPass(in, split.there, true);
          },
          [&] {
            if (rows.ns > 0) actor_terms = m.ActorPass(in, split.here, shared || split_rows);
          });
      if (split_rows) actor_terms = actor_terms.MixedWith(lane_actor_terms, split.here_weight);
      if (group != nullptr) group->SumGradients(parameters);
      RunSideBySide(lane, [&] { m.StepCritic(); }, [&] { m.StepActor(); });
      if (rows.ns > 0) {
        stats.policy_loss += actor_terms.policy_loss;
        stats.value_loss += critic_terms.value_loss;
        stats.entropy += actor_terms.entropy;
        stats.consistency_policy += actor_terms.consistency;
        stats.consistency_value += critic_terms.consistency;
        stats.approx_kl += actor_terms.approx_kl;
        stats.clip_fraction += actor_terms.clip_fraction;
        ++updates;
      }
    }
  }
  for (double* v : {&stats.policy_loss, &stats.value_loss, &stats.entropy, &stats.consistency_policy,
                    &stats.consistency_value, &stats.approx_kl, &stats.clip_fraction}) {
    *v /= std::max(1, updates);
  }
  stats.skipped_steps = m.TakeSkippedSteps();
  stats.augmented = in.augmenting > 0 || replaced > 0;
  stats.augment_element = FirstAugmentElement(in.copies);  // 0 in place: every sample has its own.
  stats.samples = S * N * (1 + in.augmenting);
  ++m.iteration;
  return stats;
}

ImitationStats MappoLearner::Imitate(const rollout::RolloutBatch& b, uint32_t epochs, std::mt19937_64& rng, double lr) {
  Impl& m = *impl_;
  CheckBatch(b);
  RateOverride rates(*m.actor_opt, *m.critic_opt, m.cfg);  // PPO's own again after it.
  m.TakeSkippedSteps();  // Counted per call.
  if (lr > 0) rates.Both(lr);
  const int N = b.agents, S = b.steps * b.envs;
  // One learner's own data, whatever its group: every rank imitates the same
  // demonstrations (or rank 0 alone, then shares its state).
  const Impl::Targets targets = m.ComputeTargets(b, nullptr);
  const torch::Tensor obs = ToTensor(b.obs), actions = ToTensor(b.actions), states = ToTensor(b.states);
  const torch::Tensor returns_t = ToTensor(targets.returns), old_v = ToTensor(targets.old_values);
  const int minibatches = static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(m.cfg.num_minibatches(), S)));
  std::vector<int64_t> order(static_cast<size_t>(S));
  ImitationStats stats;
  int updates = 0;
  for (uint32_t epoch = 0; epoch < epochs; ++epoch) {
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (int mb = 0; mb < minibatches; ++mb) {
      const int64_t begin = mb * int64_t{S} / minibatches, end = (mb + 1) * int64_t{S} / minibatches;
      std::vector<int64_t> agent_rows;
      for (int64_t k = begin; k < end; ++k)
        for (int i = 0; i < N; ++i) agent_rows.push_back(order[static_cast<size_t>(k)] * N + i);
      const torch::Tensor si = torch::tensor(std::vector<int64_t>(order.begin() + begin, order.begin() + end), torch::kLong);
      // The two networks learn apart, side by side as in Update (the critic
      // on its lane with mappo.critic_thread). The actor: the demonstrated
      // actions, σ left as it is (its exploration is PPO's to set). The
      // critic: the demonstrations' returns, as PPO's value loss fits them.
      // The actor's rows split between the threads as in Update.
      Rows rows;
      rows.agents = torch::tensor(agent_rows, torch::kLong);
      rows.na = static_cast<int64_t>(agent_rows.size());
      WorkerThread* lane = m.critic_lane.get();
      const ActorRowSplit split = SplitActorRows(rows, lane != nullptr ? m.cfg.actor_rows_on_critic_thread() : 0, N);
      const bool split_rows = split.there.na > 0;
      const auto action_loss_of = [&](const Rows& part) {
        const torch::Tensor out = m.actor(obs.index_select(0, part.agents)), demo = actions.index_select(0, part.agents);
        torch::Tensor loss =
            m.discrete ? -CategoricalLogProb(out, demo.view({-1})).mean() : (out - demo).pow(2).sum(1).mean();
        (split_rows ? loss * part.share : loss).backward();
        return loss;
      };
      torch::Tensor action_loss, lane_action_loss, value_loss;
      m.actor_opt->zero_grad();
      RunSideBySide(
          lane,
          [&] {
            const torch::Tensor values = m.critic(states.index_select(0, si)).view({-1}).repeat_interleave(N);
            value_loss = ClippedValueLoss(values, old_v.index_select(0, si).repeat_interleave(N),
                                          returns_t.index_select(0, rows.agents), m.cfg.value_clip_param(),
                                          m.cfg.huber_delta());
            m.critic_opt->zero_grad();
            (m.cfg.value_loss_coef() * value_loss).backward();
            m.StepCritic();
            if (split_rows) lane_action_loss = action_loss_of(split.there);
          },
          [&] { action_loss = action_loss_of(split.here); });
      m.StepActor();
      stats.action_loss += split_rows ? split.here_weight * action_loss.item<double>() +
                                            (1 - split.here_weight) * lane_action_loss.item<double>()
                                      : action_loss.item<double>();
      stats.value_loss += value_loss.item<double>();
      ++updates;
    }
  }
  stats.action_loss /= std::max(1, updates);
  stats.skipped_steps = m.TakeSkippedSteps();
  stats.value_loss /= std::max(1, updates);
  return stats;
}

proto::WeightsSnapshot MappoLearner::Snapshot() const {
  proto::WeightsSnapshot s = nn::ToSnapshot(impl_->actor, impl_->critic, impl_->model);
  s.set_version(impl_->iteration);
  s.set_learner_iteration(impl_->iteration);
  s.set_algorithm(proto::MAPPO);
  return s;
}

void MappoLearner::Save(proto::Checkpoint* c) const {
  *c->mutable_weights() = Snapshot();
  c->set_iteration(impl_->iteration);
  torch::serialize::OutputArchive archive, actor_archive, critic_archive;
  impl_->actor_opt->save(actor_archive);
  impl_->critic_opt->save(critic_archive);
  archive.write("actor", actor_archive);
  archive.write("critic", critic_archive);
  std::ostringstream bytes;
  archive.save_to(bytes);
  c->set_optimizer_archive(bytes.str());
  c->clear_value_norm_state();
  for (double v : impl_->value_norm.State()) c->add_value_norm_state(v);
  for (double v : impl_->reward_norm.State()) c->add_value_norm_state(v);
}

void MappoLearner::Load(const proto::Checkpoint& c) {
  nn::LoadSnapshot(c.weights(), impl_->actor, impl_->critic);
  impl_->iteration = c.iteration();
  try {
    std::istringstream bytes(c.optimizer_archive());
    torch::serialize::InputArchive archive, actor_archive, critic_archive;
    archive.load_from(bytes);
    archive.read("actor", actor_archive);
    archive.read("critic", critic_archive);
    impl_->actor_opt->load(actor_archive);
    impl_->critic_opt->load(critic_archive);
  } catch (const c10::Error& e) {
    throw Error(std::string("checkpoint: optimiser state does not load: ") + e.what_without_backtrace());
  }
  // The config's rates, not the ones saved with Adam's state.
  SetLearningRate(*impl_->actor_opt, impl_->cfg.actor_lr());
  SetLearningRate(*impl_->critic_opt, impl_->cfg.critic_lr());
  if (c.value_norm_state_size() != 6) throw Error("checkpoint: normaliser state needs 6 values");
  const auto& n = c.value_norm_state();
  impl_->value_norm.SetState({n.Get(0), n.Get(1), n.Get(2)});
  impl_->reward_norm.SetState({n.Get(3), n.Get(4), n.Get(5)});
}

}  // namespace pse::learner
