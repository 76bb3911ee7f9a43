// What the off-policy trainer and the learner service need from QMIX and
// MADDPG: one update on a sampled batch of episodes (with PSE's augmentation
// and consistency terms drawn through learner/pse/), the weights actors act
// with, checkpoints, and how actors explore. Not thread-safe.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "learner/offpolicy/episode_batch.h"
#include "proto/checkpoint.pb.h"
#include "proto/config.pb.h"
#include "rollout/episodes.h"
#include "sim/task.h"
#include "symmetry/group.h"
#include "symmetry/schedule.h"

namespace pse::learner {

struct OffPolicyStats {
  double actor_loss = 0;   // MADDPG: −Q(s, μ(o)); QMIX: 0.
  double td_loss = 0;      // Masked mean squared TD error of the joint value.
  double consistency_agent = 0;  // QMIX: per-agent Q carried through g; MADDPG: ‖μ(g·o) − g·μ(o)‖².
  double consistency_joint = 0;  // (Q(s, a) − Q(g·s, g·a))² on the joint value.
  double q_mean = 0;       // Mean joint value on the batch's real steps.
  bool augmented = false;
  int augment_element = 0;  // 1-based (NonIdentityElements order); 0: none.
  int samples = 0;          // Episode steps trained on (augmented copies included).
};

class OffPolicyLearner {
 public:
  virtual ~OffPolicyLearner() = default;

  virtual OffPolicyStats Update(const EpisodeBatch& batch, const symmetry::Lambdas& lambdas, std::mt19937_64& rng) = 0;
  virtual uint64_t updates() const = 0;
  // λ's k: rounds of env.num_envs updates (one per collected episode), as pse train counts them.
  virtual uint64_t schedule_iteration() const = 0;

  // Weights for actors: "actor.*" is the network an actor evaluates with
  // nn::EigenPolicy (QMIX: the agent Q-network; MADDPG: the policy). The
  // version counts updates; learner_iteration, λ's k, counts rounds of
  // env.num_envs updates (one per collected episode), as pse train does.
  virtual proto::WeightsSnapshot Snapshot() const = 0;
  // How actors choose actions from that network after `env_steps` steps.
  virtual rollout::Exploration ExplorationAt(uint64_t env_steps) const = 0;

  // Networks, target networks, optimiser state and counters.
  virtual void Save(proto::Checkpoint* checkpoint) const = 0;
  virtual void Load(const proto::Checkpoint& checkpoint) = 0;

  virtual const std::vector<symmetry::GroupElement>& elements() const = 0;
  // Test hook: force augmentation with this element (1-based); 0: draw.
  virtual void set_forced_augmentation(int element) = 0;
};

// QMIX or MADDPG by config.algorithm(); throws pse::Error for MAPPO or a task
// the algorithm cannot run (QMIX needs discrete actions).
std::unique_ptr<OffPolicyLearner> MakeOffPolicyLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);

// The model spec of an off-policy run's actor network (hidden sizes default to 64, 64).
proto::ModelSpec OffPolicyModelSpec(const proto::ExperimentConfig& config, const sim::TaskSpec& spec);

}  // namespace pse::learner
