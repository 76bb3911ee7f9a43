#include "learner/offpolicy/maddpg.h"

#include <torch/torch.h>

#include <cmath>

#include "core/error.h"
#include "learner/flat_adam.h"
#include "learner/offpolicy/offpolicy_terms.h"
#include "learner/pse/consistency.h"
#include "learner/pse/copies.h"
#include "learner/pse/element_draw.h"
#include "learner/tensors.h"
#include "learner/offpolicy/train_state_archive.h"
#include "nn/networks.h"

namespace pse::learner {
namespace {

constexpr double kLogitPenalty = 1e-3;  // openai/maddpg's regulariser on the actor's pre-activations.

class MaddpgLearner : public OffPolicyLearner {
 public:
  MaddpgLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec)
      : cfg_(config.off_policy()), spec_(spec), model_(OffPolicyModelSpec(config, spec)),
        elements_(LearnerElements(config)), draw_params_(DrawParamsFromConfig(config)), discrete_(spec.action.num_actions > 0),
        action_width_(discrete_ ? spec.action.num_actions : spec.action.dim) {
    if (!discrete_) model_.set_squash_means(true);
    // The critic reads the global state and every agent's action (one-hot when discrete).
    critic_model_ = model_;
    critic_model_.set_state_dim(static_cast<uint32_t>(spec.state_dim + spec.num_agents * action_width_));
    updates_per_round_ = std::max(1u, config.env().num_envs());
    torch::manual_seed(config.seed());
    actor_ = nn::Actor(model_);
    target_actor_ = nn::Actor(model_);
    critic_ = nn::Critic(critic_model_);
    target_critic_ = nn::Critic(critic_model_);
    if (!discrete_) {
      // A continuous actor's σ is the exploration noise actors add; it is not trained.
      torch::NoGradGuard no_grad;
      for (nn::Actor* a : {&actor_, &target_actor_}) (*a)->log_std().fill_(std::log(cfg_.exploration_noise()));
    }
    HardUpdate(*actor_, *target_actor_);
    HardUpdate(*critic_, *target_critic_);
    std::vector<torch::Tensor> actor_params;
    for (const auto& p : actor_->named_parameters()) {
      if (p.key() != "log_std") actor_params.push_back(p.value());
    }
    actor_opt_ = std::make_unique<FlatAdam>(actor_params, torch::optim::AdamOptions(cfg_.lr()));
    critic_opt_ = std::make_unique<FlatAdam>(critic_->parameters(), torch::optim::AdamOptions(cfg_.lr()));
  }

  OffPolicyStats Update(const EpisodeBatch& batch, const symmetry::Lambdas& lambdas, std::mt19937_64& rng) override {
    OffPolicyStats stats;
    const SymmetryDraw draw = DrawSymmetry(elements_, lambdas, draw_params_, rng, forced_element_);
    stats.augmented = draw.augment;
    stats.augment_element = draw.augment_element();
    const symmetry::GroupElement& g = elements_.at(draw.element);
    const EpisodeBatch joined = BatchUnderDraw(spec_, elements_, draw, batch);
    const int64_t B = joined.episodes, T = joined.steps, N = joined.agents;
    const int64_t O = spec_.obs_dim, S = spec_.state_dim, W = action_width_;

    // Real steps only, as transitions; the original half's rows come first.
    const torch::Tensor mask = ToTensor(joined.mask).view({B, T});
    const torch::Tensor valid = mask.reshape({-1}).nonzero().squeeze(1);
    const int64_t R0 = static_cast<int64_t>(batch.mask.sum()), R = valid.size(0);
    const int64_t trained = draw.augment ? R : R0;
    auto steps = [&](const torch::Tensor& x, int64_t first) {  // B × (T+1) × … → valid rows of steps first..first+T−1.
      return x.narrow(1, first, T).reshape({B * T, -1}).index_select(0, valid);
    };
    const torch::Tensor obs_all = ToTensor(joined.obs).view({B, T + 1, N * O});
    const torch::Tensor states_all = ToTensor(joined.states).view({B, T + 1, S});
    const torch::Tensor obs = steps(obs_all, 0).view({R * N, O}), next_obs = steps(obs_all, 1).view({R * N, O});
    const torch::Tensor s = steps(states_all, 0), next_s = steps(states_all, 1);
    const torch::Tensor actions = JointActions(ToTensor(joined.actions).view({B * T, N * spec_.action.dim}).index_select(0, valid));
    torch::Tensor rewards = ToTensor(joined.rewards).index_select(0, valid);
    if (cfg_.standardise_rewards()) {
      reward_scaler_->Observe(rewards.narrow(0, 0, R0));
      rewards = reward_scaler_->Standardise(rewards);
    }
    const torch::Tensor terminal = ToTensor(joined.terminal).index_select(0, valid);

    // Critic: TD towards r + γ·(1 − terminal)·Q′(s′, μ′(o′)).
    torch::Tensor targets;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_out = target_actor_(next_obs);
      const torch::Tensor next_actions =
          (discrete_ && cfg_.maddpg_greedy_targets()
               ? torch::one_hot(next_out.argmax(-1), W).to(torch::kFloat32)
               : PolicyActions(next_out))
              .view({R, N * W});
      targets = TdTargets(rewards, terminal, target_critic_(torch::cat({next_s, next_actions}, 1)).view({-1}), cfg_.gamma());
    }
    const torch::Tensor q = critic_(torch::cat({s, actions}, 1)).view({-1});
    const torch::Tensor ones = torch::ones({trained});
    const torch::Tensor td_loss = MaskedMeanSquare(q.narrow(0, 0, trained) - targets.narrow(0, 0, trained), ones);
    torch::Tensor critic_loss = td_loss;
    const torch::Tensor s_joint = AddConsistencyTerms(
        &critic_loss, {draw}, [&](size_t) { return ValueConsistency(q.narrow(0, 0, R0), q.narrow(0, R0, R0)); });
    if (s_joint.defined()) stats.consistency_joint = s_joint.item<double>();
    critic_opt_->zero_grad();
    critic_loss.backward();
    torch::nn::utils::clip_grad_norm_(critic_->parameters(), cfg_.max_grad_norm());
    critic_opt_->step();

    // Actor: agent i's action from the policy, the others' from the batch.
    const torch::Tensor out = actor_(obs);  // R·N × W.
    const torch::Tensor policy_actions = PolicyActions(out).view({R, N, W});
    // The partners' actions: from the batch (openai/maddpg) or the current policy, detached (EPyMARL).
    const torch::Tensor batch_actions =
        cfg_.maddpg_policy_partners() ? policy_actions.detach() : actions.view({R, N, W});
    torch::Tensor actor_loss = torch::zeros({});
    const bool expected = discrete_ && cfg_.maddpg_expected_q();
    const torch::Tensor probs = expected ? torch::softmax(out, -1).view({R, N, W}) : torch::Tensor();
    for (int64_t i = 0; i < N; ++i) {
      const torch::Tensor agent = torch::zeros({1, N, 1}).index_fill_(1, torch::tensor({i}), 1.0);
      if (expected) {
        // E_{a~π(·|oᵢ)} Q(s, a₋ᵢ, a): every action of agent i, weighted by its probability.
        // The gradient reaches the actor through the probabilities only, so the
        // critic runs without a graph: its backward was 40 % of an update.
        torch::Tensor q;
        {
          torch::NoGradGuard no_grad;
          const torch::Tensor each = torch::eye(W).view({1, W, 1, W});  // Agent i's action a, one-hot.
          const torch::Tensor joint =
              (batch_actions.unsqueeze(1) * (1 - agent.unsqueeze(1)) + each * agent.unsqueeze(1)).reshape({R * W, N * W});
          q = critic_(torch::cat({s.repeat_interleave(W, 0), joint}, 1)).view({R, W});
        }
        const torch::Tensor value = (probs.select(1, i) * q).sum(1);
        actor_loss = actor_loss - value.narrow(0, 0, trained).mean() / double(N);
        continue;
      }
      const torch::Tensor joint = (batch_actions * (1 - agent) + policy_actions * agent).view({R, N * W});
      actor_loss = actor_loss - critic_(torch::cat({s, joint}, 1)).view({-1}).narrow(0, 0, trained).mean() / double(N);
    }
    actor_loss = actor_loss + kLogitPenalty * out.pow(2).mean();
    const torch::Tensor s_agent = AddConsistencyTerms(&actor_loss, {draw}, [&](size_t) {
      // The policy at g·o against the policy at o carried through g.
      const torch::Tensor mine = Deterministic(out.narrow(0, 0, R0 * N)), copy = Deterministic(out.narrow(0, R0 * N, R0 * N));
      return ActionConsistency(copy, ActionCarry(spec_, g)(mine));
    });
    if (s_agent.defined()) stats.consistency_agent = s_agent.item<double>();
    actor_opt_->zero_grad();
    actor_loss.backward();
    torch::nn::utils::clip_grad_norm_(actor_->parameters(), cfg_.max_grad_norm());
    actor_opt_->step();
    critic_opt_->zero_grad();  // The actor loss (without expected-Q) reached the critic's gradients too; not applied.

    PolyakUpdate(*actor_, *target_actor_, cfg_.target_update_tau());
    PolyakUpdate(*critic_, *target_critic_, cfg_.target_update_tau());
    ++updates_;
    stats.td_loss = td_loss.item<double>();
    stats.actor_loss = actor_loss.item<double>();
    stats.q_mean = q.narrow(0, 0, R0).mean().item<double>();
    stats.samples = static_cast<int>(trained);
    return stats;
  }

  uint64_t updates() const override { return updates_; }
  uint64_t schedule_iteration() const override { return updates_ / updates_per_round_; }

  proto::WeightsSnapshot Snapshot() const override {
    proto::WeightsSnapshot s;
    *s.mutable_spec() = model_;
    nn::AppendModuleTensors(*actor_, "actor.", &s);
    nn::AppendModuleTensors(*critic_, "critic.", &s);
    s.set_version(updates_);
    s.set_learner_iteration(schedule_iteration());
    s.set_algorithm(proto::MADDPG);
    return s;
  }

  // Discrete actors act by sampling their softmax (what a Gumbel-softmax
  // sample's argmax is); continuous ones add their fixed σ to tanh(μ).
  rollout::Exploration ExplorationAt(uint64_t) const override { return {}; }

  void Save(proto::Checkpoint* c) const override {
    *c->mutable_weights() = Snapshot();
    c->set_iteration(updates_);
    c->set_optimizer_archive(SaveTrainState(TrainState()));
  }

  void Load(const proto::Checkpoint& c) override {
    if (c.weights().algorithm() != proto::MADDPG) throw Error("checkpoint: not a MADDPG checkpoint");
    nn::LoadModuleTensors(c.weights(), "actor.", *actor_);
    nn::LoadModuleTensors(c.weights(), "critic.", *critic_);
    updates_ = c.iteration();
    LoadTrainState(c.optimizer_archive(), TrainState(), "MADDPG optimisers or target networks");
  }

  const std::vector<symmetry::GroupElement>& elements() const override { return elements_; }
  void set_forced_augmentation(int element) override { forced_element_ = element; }

 private:
  std::vector<ArchivePart> TrainState() const {
    return {{"actor_optimizer", nullptr, actor_opt_.get()},
            {"critic_optimizer", nullptr, critic_opt_.get()},
            {"target_actor", target_actor_.ptr().get(), nullptr},
            {"target_critic", target_critic_.ptr().get(), nullptr},
            {"reward_scaler", reward_scaler_.ptr().get(), nullptr}};
  }
  // Batch actions (rows × N·action.dim) as the critic reads them: one-hot per agent when discrete.
  torch::Tensor JointActions(const torch::Tensor& actions) const {
    if (!discrete_) return actions;
    return torch::one_hot(actions.to(torch::kLong), action_width_).to(torch::kFloat32).view({actions.size(0), -1});
  }
  // The actor's actions from its outputs: a straight-through Gumbel-softmax
  // sample (discrete) or tanh(μ) (continuous).
  torch::Tensor PolicyActions(const torch::Tensor& out) const {
    return discrete_ ? StraightThroughGumbel(out) : torch::tanh(out);
  }
  // What consistency compares: action probabilities, or tanh(μ).
  torch::Tensor Deterministic(const torch::Tensor& out) const {
    return discrete_ ? torch::softmax(out, -1) : torch::tanh(out);
  }

  proto::OffPolicyConfig cfg_;
  sim::TaskSpec spec_;
  proto::ModelSpec model_, critic_model_;
  std::vector<symmetry::GroupElement> elements_;
  DrawParams draw_params_;  // MADDPG takes one element per update whatever symmetry.copies says.
  bool discrete_;
  int action_width_;
  nn::Actor actor_{nullptr}, target_actor_{nullptr};
  nn::Critic critic_{nullptr}, target_critic_{nullptr};
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_;
  RewardScaler reward_scaler_;
  uint64_t updates_ = 0;
  uint64_t updates_per_round_ = 1;  // env.num_envs: a round is one episode, so one update, per env.
  int forced_element_ = 0;
};

}  // namespace

std::unique_ptr<OffPolicyLearner> MakeMaddpgLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec) {
  return std::make_unique<MaddpgLearner>(config, spec);
}

}  // namespace pse::learner
