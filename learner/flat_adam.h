// Adam over a network's parameter tensors as if they were one. LibTorch's Adam
// runs eight small operations and two string-keyed state lookups per tensor
// per step; on the learners' small networks (9 to 15 tensors of a few
// thousand numbers each) that bookkeeping, not the arithmetic, is most of a
// step. FlatAdam keeps every tensor's moment estimates as views into two flat
// buffers and runs Adam's update on those: the same operations on the same
// numbers, element for element, so a run is bit for bit the one
// torch::optim::Adam makes (tests/flat_adam_test.cc), and its state saves and
// loads as Adam's (checkpoints are interchangeable). Steps it cannot fuse
// (several parameter groups, AMSGrad, weight decay, a closure, tensors whose
// step counts differ) it leaves to Adam. Not thread-safe, like Adam.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace pse::learner {

class FlatAdam : public torch::optim::Adam {
 public:
  FlatAdam(const std::vector<torch::Tensor>& params, const torch::optim::AdamOptions& options);

  torch::Tensor step(LossClosure closure = nullptr) override;
  void load(torch::serialize::InputArchive& archive) override;
  uint64_t fused_steps() const { return fused_steps_; }  // Steps that ran on the flat buffers.

 private:
  // The flat buffers for `live` (this step's parameters with a gradient):
  // kept while the same tensors step, built again (from Adam's state where
  // there is one) when they change. False: not fusable this step.
  bool Prepare(const std::vector<torch::Tensor>& live);

  std::vector<torch::Tensor> params_;  // The tensors the buffers are for, in order.
  std::vector<torch::optim::AdamParamState*> states_;
  torch::Tensor avg_, avg_sq_, denom_;
  std::vector<torch::Tensor> avg_views_, denom_views_;
  bool stale_ = true;  // load() replaced the state the views were.
  uint64_t fused_steps_ = 0;
};

}  // namespace pse::learner
