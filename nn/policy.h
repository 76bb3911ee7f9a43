// What acts in an environment: a network from observations to logits
// (discrete) or Gaussian means, and the sampling on top of it. The Eigen MLP
// (eigen_policy.h) is what actors and robots run; networks the Eigen path
// does not have (wildlife's MPN / EQ-MPN) act through LibTorch in `pse train`
// and `pse eval` (torch_policy.h). Thread-compatible; Act takes the caller's
// random stream.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>

#include "proto/weights.pb.h"

namespace pse::nn {

struct ActResult {
  Eigen::MatrixXf actions;    // batch × action.dim (discrete: the index as a float).
  Eigen::VectorXf log_probs;  // batch.
};

class Policy {
 public:
  virtual ~Policy() = default;

  virtual const proto::ModelSpec& spec() const = 0;
  virtual uint64_t version() const = 0;

  // Logits (discrete: batch × num_actions) or means (batch × action_dim) for
  // a batch of observations (batch × obs_dim). Networks that pass messages
  // between agents take whole joint observations: rows in groups of
  // spec().num_agents, agents contiguous.
  virtual Eigen::MatrixXf Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const = 0;

  // Samples (or, deterministic, takes the mode of) one action per row.
  ActResult Act(const Eigen::Ref<const Eigen::MatrixXf>& obs, std::mt19937_64& rng, bool deterministic = false) const;

 protected:
  // Continuous actions: the state-independent log standard deviations.
  virtual Eigen::RowVectorXf log_std() const { return {}; }
};

}  // namespace pse::nn
