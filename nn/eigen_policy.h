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

#include "nn/policy.h"
#include "proto/weights.pb.h"

namespace pse::nn {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class EigenPolicy final : public Policy {
 public:
  // Loads the "actor.*" tensors of a snapshot. Throws pse::Error for a
  // network other than the MLP (MPN / EQ-MPN: LibTorch only, torch_policy.h),
  // a tensor missing, misshapen or not finite, or a log σ above kMaxLogStd.
  static EigenPolicy FromSnapshot(const proto::WeightsSnapshot& snapshot);
  static constexpr float kMaxLogStd = 20.f;

  Eigen::MatrixXf Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const override;
  const proto::ModelSpec& spec() const override { return spec_; }
  uint64_t version() const override { return version_; }

 private:
  Eigen::RowVectorXf log_std() const override { return log_std_; }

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
