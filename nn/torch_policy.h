// A policy that runs the LibTorch actor: for the networks the Eigen path
// does not have (wildlife's MPN / EQ-MPN, with convolutions and messages
// between drones). `pse train` and `pse eval` act with it; actors and robots
// never do (they link no LibTorch). Forward takes whole joint observations
// (rows in groups of num_agents). Not thread-safe.
#pragma once

#include <memory>

#include "nn/policy.h"

namespace pse::nn {

// The policy a snapshot's actor needs: the Eigen MLP, or LibTorch for MPN /
// EQ-MPN. Throws pse::Error for a malformed snapshot.
std::unique_ptr<Policy> MakePolicy(const proto::WeightsSnapshot& snapshot);

class TorchPolicy final : public Policy {
 public:
  explicit TorchPolicy(const proto::WeightsSnapshot& snapshot);
  ~TorchPolicy() override;

  Eigen::MatrixXf Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const override;
  const proto::ModelSpec& spec() const override { return spec_; }
  uint64_t version() const override { return version_; }

 private:
  Eigen::RowVectorXf log_std() const override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  proto::ModelSpec spec_;
  uint64_t version_ = 0;
};

}  // namespace pse::nn
