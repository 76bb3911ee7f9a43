#include "learner/offpolicy/qmix.h"

#include <torch/torch.h>

#include <algorithm>

#include "core/error.h"
#include "learner/flat_adam.h"
#include "learner/pse/consistency.h"
#include "learner/pse/copies.h"
#include "learner/pse/element_draw.h"
#include "learner/offpolicy/offpolicy_terms.h"
#include "learner/tensors.h"
#include "learner/offpolicy/train_state_archive.h"
#include "nn/networks.h"
#include "nn/qmix_mixer.h"

namespace pse::learner {
namespace {

class QmixLearner : public OffPolicyLearner {
 public:
  QmixLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec)
      : cfg_(config.off_policy()), spec_(spec), model_(OffPolicyModelSpec(config, spec)),
        elements_(LearnerElements(config)),
        draw_params_(DrawParamsFromConfig(config)) {
    if (spec.action.num_actions == 0) throw Error("qmix: " + spec.name + " has continuous actions; QMIX needs discrete ones");
    updates_per_round_ = std::max(1u, config.env().num_envs());
    torch::manual_seed(config.seed());
    agent_ = nn::Actor(model_);
    target_agent_ = nn::Actor(model_);
    const int embed = static_cast<int>(cfg_.mixing_embed()), hyper = static_cast<int>(cfg_.hypernet_hidden());
    mixer_ = nn::QMixer(spec.num_agents, spec.state_dim, embed, hyper);
    target_mixer_ = nn::QMixer(spec.num_agents, spec.state_dim, embed, hyper);
    HardUpdate(*agent_, *target_agent_);
    HardUpdate(*mixer_, *target_mixer_);
    std::vector<torch::Tensor> params = agent_->parameters();
    for (const auto& p : mixer_->parameters()) params.push_back(p);
    optimizer_ = std::make_unique<FlatAdam>(params, torch::optim::AdamOptions(cfg_.lr()));
  }

  OffPolicyStats Update(const EpisodeBatch& batch, const symmetry::Lambdas& lambdas, std::mt19937_64& rng) override {
    OffPolicyStats stats;
    const SymmetryDraw draw = DrawSymmetry(elements_, lambdas, draw_params_, rng, forced_element_);
    stats.augmented = draw.augment;
    stats.augment_element = draw.augment_element();
    // One forward pass over [batch; its copy under g] serves the TD loss of
    // both halves (when augmenting) and the consistency terms.
    const EpisodeBatch joined = BatchUnderDraw(spec_, elements_, draw, batch);
    const int64_t B0 = batch.episodes, B = joined.episodes, T = joined.steps, N = joined.agents;
    const int64_t A = spec_.action.num_actions, S = spec_.state_dim;

    const torch::Tensor obs = ToTensor(joined.obs);
    const torch::Tensor states = ToTensor(joined.states).view({B, T + 1, S});
    const torch::Tensor actions = ToTensor(joined.actions).to(torch::kLong).view({B, T, N, 1});
    const torch::Tensor terminal = ToTensor(joined.terminal).view({B, T});
    const torch::Tensor mask = ToTensor(joined.mask).view({B, T});
    torch::Tensor rewards = ToTensor(joined.rewards).view({B, T});
    if (cfg_.standardise_rewards()) {
      reward_scaler_->Observe(rewards.narrow(0, 0, B0).masked_select(mask.narrow(0, 0, B0) > 0));
      rewards = reward_scaler_->Standardise(rewards);
    }

    const torch::Tensor q_all = agent_(obs).view({B, T + 1, N, A});
    const torch::Tensor chosen = q_all.narrow(1, 0, T).gather(3, actions).squeeze(3);  // B × T × N.
    const torch::Tensor q_tot = mixer_(chosen.reshape({B * T, N}), states.narrow(1, 0, T).reshape({B * T, S})).view({B, T});
    torch::Tensor targets;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor target_q =
          DoubleQ(q_all.narrow(1, 1, T), target_agent_(obs).view({B, T + 1, N, A}).narrow(1, 1, T));  // B × T × N.
      const torch::Tensor next_tot =
          target_mixer_(target_q.reshape({B * T, N}), states.narrow(1, 1, T).reshape({B * T, S})).view({B, T});
      targets = TdTargets(rewards, terminal, next_tot, cfg_.gamma());
    }
    const int64_t trained = draw.augment ? B : B0;
    const torch::Tensor td_loss =
        MaskedMeanSquare(q_tot.narrow(0, 0, trained) - targets.narrow(0, 0, trained), mask.narrow(0, 0, trained));
    torch::Tensor loss = td_loss;
    AddConsistencyTerms(&loss, {draw}, [&](size_t) {
      // Real steps of the original half and the same steps of the copy.
      const torch::Tensor valid = mask.narrow(0, 0, B0).reshape({-1}).nonzero().squeeze(1);
      auto steps_of = [&](const torch::Tensor& x, int64_t first) {  // x: B × T × … → valid rows.
        return x.narrow(0, first, B0).reshape({B0 * T, -1}).index_select(0, valid);
      };
      const torch::Tensor q_o = steps_of(q_all.narrow(1, 0, T), 0).reshape({-1, A});
      const torch::Tensor q_g = steps_of(q_all.narrow(1, 0, T), B0).reshape({-1, A});
      const torch::Tensor s_agent = QValueConsistency(q_g, q_o, ActionCarry(spec_, elements_.at(draw.element)).action_map());
      const torch::Tensor s_joint = ValueConsistency(steps_of(q_tot, 0), steps_of(q_tot, B0));
      stats.consistency_agent = s_agent.item<double>();
      stats.consistency_joint = s_joint.item<double>();
      return s_agent + s_joint;
    });
    optimizer_->zero_grad();
    loss.backward();
    std::vector<torch::Tensor> params = agent_->parameters();
    for (const auto& p : mixer_->parameters()) params.push_back(p);
    torch::nn::utils::clip_grad_norm_(params, cfg_.max_grad_norm());
    optimizer_->step();
    if (++updates_ % std::max(1u, cfg_.target_update_interval()) == 0) {
      HardUpdate(*agent_, *target_agent_);
      HardUpdate(*mixer_, *target_mixer_);
    }
    torch::NoGradGuard no_grad;
    stats.td_loss = td_loss.item<double>();
    stats.q_mean = ((q_tot.narrow(0, 0, B0) * mask.narrow(0, 0, B0)).sum() / mask.narrow(0, 0, B0).sum().clamp_min(1.0))
                       .item<double>();
    stats.samples = static_cast<int>(joined.mask.head(trained * T).sum());
    return stats;
  }

  uint64_t updates() const override { return updates_; }
  uint64_t schedule_iteration() const override { return updates_ / updates_per_round_; }

  proto::WeightsSnapshot Snapshot() const override {
    proto::WeightsSnapshot s;
    *s.mutable_spec() = model_;
    nn::AppendModuleTensors(*agent_, "actor.", &s);
    nn::AppendModuleTensors(*mixer_, "mixer.", &s);
    s.set_version(updates_);
    s.set_learner_iteration(schedule_iteration());
    s.set_algorithm(proto::QMIX);
    return s;
  }

  rollout::Exploration ExplorationAt(uint64_t env_steps) const override {
    const double progress = std::min(1.0, double(env_steps) / std::max<double>(1.0, double(cfg_.epsilon_anneal_steps())));
    return rollout::Exploration::EpsilonGreedy(cfg_.epsilon_start() + progress * (cfg_.epsilon_end() - cfg_.epsilon_start()));
  }

  void Save(proto::Checkpoint* c) const override {
    *c->mutable_weights() = Snapshot();
    c->set_iteration(updates_);
    c->set_optimizer_archive(SaveTrainState(TrainState()));
  }

  void Load(const proto::Checkpoint& c) override {
    if (c.weights().algorithm() != proto::QMIX) throw Error("checkpoint: not a QMIX checkpoint");
    nn::LoadModuleTensors(c.weights(), "actor.", *agent_);
    nn::LoadModuleTensors(c.weights(), "mixer.", *mixer_);
    updates_ = c.iteration();
    LoadTrainState(c.optimizer_archive(), TrainState(), "QMIX optimiser or target networks");
  }

  const std::vector<symmetry::GroupElement>& elements() const override { return elements_; }
  void set_forced_augmentation(int element) override { forced_element_ = element; }

 private:
  std::vector<ArchivePart> TrainState() const {
    return {{"optimizer", nullptr, optimizer_.get()},
            {"target_agent", target_agent_.ptr().get(), nullptr},
            {"target_mixer", target_mixer_.ptr().get(), nullptr},
            {"reward_scaler", reward_scaler_.ptr().get(), nullptr}};
  }

  proto::OffPolicyConfig cfg_;
  sim::TaskSpec spec_;
  proto::ModelSpec model_;
  std::vector<symmetry::GroupElement> elements_;
  DrawParams draw_params_;  // QMIX takes one element per update whatever symmetry.copies says.
  nn::Actor agent_{nullptr}, target_agent_{nullptr};
  nn::QMixer mixer_{nullptr}, target_mixer_{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer_;
  RewardScaler reward_scaler_;
  uint64_t updates_ = 0;
  uint64_t updates_per_round_ = 1;  // env.num_envs: a round is one episode, so one update, per env.
  int forced_element_ = 0;
};

}  // namespace

std::unique_ptr<OffPolicyLearner> MakeQmixLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec) {
  return std::make_unique<QmixLearner>(config, spec);
}

}  // namespace pse::learner
