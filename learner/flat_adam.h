// Adam over a network's parameter tensors as if they were one. LibTorch's Adam
// runs eight small operations and a string-keyed state lookup per tensor per
// step; on the learners' small networks (9 to 26 tensors of a few thousand
// numbers each) that bookkeeping, not the arithmetic, is most of a step.
// FlatAdam keeps the tensors' moment estimates as views into flat buffers, one
// set per step count (Adam's bias corrections depend on it: a tensor that got
// its first gradient later is a step behind), and runs Adam's update on those:
// the same operations on the same numbers, element for element, so a run is
// bit for bit the one torch::optim::Adam makes (tests/flat_adam_test.cc), and
// its state saves and loads as Adam's (checkpoints are interchangeable). Steps
// it cannot fuse — several parameter groups, AMSGrad, weight decay, a closure,
// sparse gradients, tensors that are not contiguous float32 on the CPU, state
// of another shape — it leaves to Adam. Not thread-safe, like Adam.
#pragma once

#include <torch/optim/adam.h>
#include <torch/serialize/archive.h>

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
  // Tensors at one step count, their Adam states and the buffers those are views into.
  struct StepGroup {
    std::vector<torch::Tensor> params;
    std::vector<torch::optim::AdamParamState*> states;
    torch::Tensor avg, avg_sq, denom;
    std::vector<torch::Tensor> avg_views, denom_views;
  };

  // True if the groups still hold `live` (this step's tensors with a
  // gradient, in order) at one step count each.
  bool GroupsHold(const std::vector<torch::Tensor>& live) const;
  // Groups `live` by step count into new buffers, Adam's state copied in
  // (zeros and step 0 where there is none). False: not fusable.
  bool BindBuffers(const std::vector<torch::Tensor>& live);

  std::vector<torch::Tensor> bound_;  // The tensors the groups hold, in the parameters' order.
  std::vector<StepGroup> groups_;
  bool state_replaced_ = true;  // load() put new tensors in Adam's state: bind again.
  uint64_t fused_steps_ = 0;
};

}  // namespace pse::learner
