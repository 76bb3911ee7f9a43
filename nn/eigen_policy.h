// The actor network evaluated with Eigen only: what actors and robots run
// between steps, with no LibTorch anywhere in the process (a Raspberry Pi on
// an e-puck can run it).
//
// Network (nn/networks.h builds the same in LibTorch): optional LayerNorm on
// the input, then per hidden layer Linear → activation → LayerNorm, then a
// Linear head giving logits (discrete) or means (Gaussian, with a learned
// state-independent log standard deviation). With spec.squash_means the means
// pass through tanh (MADDPG's deterministic actors; their σ is the
// exploration noise). Loading throws pse::Error for a snapshot that lacks a
// tensor or has a wrong shape. Thread-compatible; Act takes the caller's
// random stream.
#pragma once

#include <Eigen/Core>

#include <random>
#include <string>
#include <vector>

#include "proto/weights.pb.h"

namespace pse::nn {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct ActResult {
  Eigen::MatrixXf actions;    // batch × action.dim (discrete: the index as a float).
  Eigen::VectorXf log_probs;  // batch.
};

class EigenPolicy {
 public:
  // Loads the "actor.*" tensors of a snapshot.
  static EigenPolicy FromSnapshot(const proto::WeightsSnapshot& snapshot);

  // Logits (discrete: batch × num_actions) or means (batch × action_dim) for
  // a batch of observations (batch × obs_dim).
  Eigen::MatrixXf Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const;

  // Samples (or, deterministic, takes the mode of) one action per row.
  ActResult Act(const Eigen::Ref<const Eigen::MatrixXf>& obs, std::mt19937_64& rng, bool deterministic = false) const;

  const proto::ModelSpec& spec() const { return spec_; }
  uint64_t version() const { return version_; }

 private:
  struct Layer {
    Eigen::MatrixXf weight_t;  // in × out (transposed once at load).
    Eigen::RowVectorXf bias;
    Eigen::RowVectorXf norm_gain, norm_bias;  // Empty: no LayerNorm.
  };
  proto::ModelSpec spec_;
  uint64_t version_ = 0;
  Eigen::RowVectorXf input_gain_, input_bias_;  // Empty: no input LayerNorm.
  std::vector<Layer> hidden_;
  Layer head_;
  Eigen::RowVectorXf log_std_;
};

// LayerNorm of each row (biased variance, ε = 1e-5), as torch::nn::LayerNorm.
void LayerNormRows(Eigen::MatrixXf* x, const Eigen::RowVectorXf& gain, const Eigen::RowVectorXf& bias);

}  // namespace pse::nn
