// FlatAdam (learner/flat_adam.h) against torch::optim::Adam: the same
// parameters after every step, bit for bit, and states that load into each other.
#include "learner/flat_adam.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <sstream>

namespace pse::learner {
namespace {

// A network's worth of tensors; odd sizes first, so that in the flat buffers a
// tensor's elements fall at other places of the vectorised loops than alone,
// and one of more than 32k numbers (LibTorch's grain for splitting a loop).
std::vector<torch::Tensor> Parameters(uint64_t seed) {
  torch::manual_seed(seed);
  std::vector<torch::Tensor> ps;
  for (auto shape : std::vector<std::vector<int64_t>>{
           {3}, {7, 5}, {33}, {64, 18}, {64}, {64}, {64}, {64, 64}, {190, 190}, {5, 64}, {5}, {1}}) {
    ps.push_back(torch::randn(shape).requires_grad_());
  }
  return ps;
}

std::vector<torch::Tensor> Copies(const std::vector<torch::Tensor>& ps) {
  std::vector<torch::Tensor> out;
  for (const auto& p : ps) out.push_back(p.detach().clone().requires_grad_());
  return out;
}

// Gradients for step `k` (the same for every set): none for the tensors `skipped` says.
void SetGradients(std::vector<torch::Tensor>& ps, int k, const std::function<bool(size_t, int)>& skipped = {}) {
  torch::manual_seed(1000 + k);
  for (size_t i = 0; i < ps.size(); ++i) {
    torch::Tensor g = torch::randn(ps[i].sizes()) * (1 + 0.1 * k);
    ps[i].mutable_grad() = skipped && skipped(i, k) ? torch::Tensor() : g;
  }
}

// Bit for bit: the float32 patterns compared as integers (−0 is not +0).
void ExpectBitIdentical(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, int step) {
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(torch::equal(a[i].detach().view(torch::kInt32), b[i].detach().view(torch::kInt32)))
        << "tensor " << i << " at step " << step;
  }
}

void SetLr(torch::optim::Optimizer& o, double lr) {
  for (auto& group : o.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

void StepBoth(torch::optim::Adam& adam, FlatAdam& fused, std::vector<torch::Tensor>& plain,
              std::vector<torch::Tensor>& flat, int k, const std::function<bool(size_t, int)>& skipped = {}) {
  SetGradients(plain, k, skipped);
  SetGradients(flat, k, skipped);
  adam.step();
  fused.step();
  ExpectBitIdentical(plain, flat, k);
}

TEST(FlatAdamTest, StepsAsAdamDoesBitForBitAsRatesChangeOnOneThreadAndTwo) {
  for (const int threads : {1, 2}) {
    const int before = torch::get_num_threads();
    torch::set_num_threads(threads);
    std::vector<torch::Tensor> plain = Parameters(1), flat = Copies(plain);
    const auto options = torch::optim::AdamOptions(7e-4).eps(1e-5);
    torch::optim::Adam adam(plain, options);
    FlatAdam fused(flat, options);
    for (int k = 1; k <= 60; ++k) {
      if (k == 20) {  // As mappo's RateOverride scales the rates for one update.
        SetLr(adam, 2.1e-3);
        SetLr(fused, 2.1e-3);
      }
      StepBoth(adam, fused, plain, flat, k);
    }
    torch::set_num_threads(before);
    EXPECT_FALSE(torch::equal(plain[0], Parameters(1)[0])) << "the steps moved the parameters";
    EXPECT_EQ(fused.fused_steps(), 60u) << "every step ran on the flat buffers (" << threads << " threads)";
  }
}

TEST(FlatAdamTest, TensorsThatMissedStepsKeepTheirOwnCountsAndTheOthersTheirs) {
  std::vector<torch::Tensor> plain = Parameters(2), flat = Copies(plain);
  torch::optim::Adam adam(plain, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(flat, torch::optim::AdamOptions(1e-3));
  // Tensor 4 has no gradient on every third step (Adam leaves it alone then);
  // tensor 6 gets its first at step 5 (as a learned σ after a warm start).
  const auto skipped = [](size_t i, int k) { return (i == 4 && k % 3 == 0) || (i == 6 && k < 5); };
  for (int k = 1; k <= 30; ++k) {
    const torch::Tensor before = flat[4].detach().clone();
    StepBoth(adam, fused, plain, flat, k, skipped);
    if (k % 3 == 0) {
      EXPECT_TRUE(torch::equal(flat[4], before)) << "step " << k;
    }
  }
  EXPECT_EQ(fused.fused_steps(), 30u) << "each step count its own buffers: nothing left to Adam";
}

// The tensors with gradients change between steps while one tensor falls
// behind: a, b fused; a, c (c fresh); then a, b again, where b is a step
// behind a and must keep its own bias correction.
TEST(FlatAdamTest, ASetOfTensorsThatComesBackAfterOthersSteppedKeepsEachCount) {
  std::vector<torch::Tensor> plain = Parameters(3), flat = Copies(plain);
  torch::optim::Adam adam(plain, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(flat, torch::optim::AdamOptions(1e-3));
  const auto pattern = [](size_t i, int k) {
    if (i == 1) return k % 2 == 0;  // b: odd steps.
    if (i == 2) return k % 2 == 1;  // c: even steps.
    return false;
  };
  for (int k = 1; k <= 12; ++k) StepBoth(adam, fused, plain, flat, k, pattern);
}

// A step FlatAdam leaves to Adam (a closure) moves only the tensors that have
// a gradient then; the next fused step over the full set sees the counts differ.
TEST(FlatAdamTest, AStepLeftToAdamThatSkippedATensorIsSeenByTheNextFusedStep) {
  std::vector<torch::Tensor> plain = Parameters(5), flat = Copies(plain);
  torch::optim::Adam adam(plain, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(flat, torch::optim::AdamOptions(1e-3));
  const auto without_5 = [](size_t i, int) { return i == 5; };
  for (int k = 1; k <= 9; ++k) {
    if (k % 4 == 2) {  // By closure, without tensor 5's gradient.
      SetGradients(plain, k, without_5);
      SetGradients(flat, k, without_5);
      const auto closure = [] { return torch::zeros({}); };
      adam.step(closure);
      fused.step(closure);
      ExpectBitIdentical(plain, flat, k);
    } else {
      StepBoth(adam, fused, plain, flat, k);
    }
  }
  EXPECT_EQ(fused.fused_steps(), 7u);
}

std::string Saved(const torch::optim::Optimizer& o) {
  torch::serialize::OutputArchive archive;
  o.save(archive);
  std::ostringstream out;
  archive.save_to(out);
  return out.str();
}

void Load(torch::optim::Optimizer& o, const std::string& saved) {
  std::istringstream in(saved);
  torch::serialize::InputArchive archive;
  archive.load_from(in);
  o.load(archive);
}

TEST(FlatAdamTest, ItsStateLoadsIntoAdamAndAdamsIntoItEvenAfterItStepped) {
  std::vector<torch::Tensor> a = Parameters(4), b = Copies(a);
  torch::optim::Adam adam(a, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(b, torch::optim::AdamOptions(1e-3));
  for (int k = 1; k <= 10; ++k) StepBoth(adam, fused, a, b, k);
  const std::string fused_saved = Saved(fused), adam_saved = Saved(adam);
  // Each optimiser goes on from the other's save; the FlatAdam one has stepped
  // before, on other values, so its buffers are stale until it binds the loaded state.
  std::vector<torch::Tensor> c = Copies(b), d = Copies(a);
  torch::optim::Adam adam_from_fused(c, torch::optim::AdamOptions(1e-3));
  FlatAdam fused_from_adam(d, torch::optim::AdamOptions(1e-3));
  for (int k = 1; k <= 3; ++k) {
    SetGradients(d, 500 + k);
    fused_from_adam.step();
  }
  for (size_t i = 0; i < d.size(); ++i) d[i].detach().copy_(a[i].detach());  // Back to the saved parameters.
  Load(adam_from_fused, fused_saved);
  Load(fused_from_adam, adam_saved);
  for (int k = 11; k <= 20; ++k) {
    for (auto* ps : {&a, &b, &c, &d}) SetGradients(*ps, k);
    adam.step();
    fused.step();
    adam_from_fused.step();
    fused_from_adam.step();
    ExpectBitIdentical(a, b, k);
    ExpectBitIdentical(a, c, k);
    ExpectBitIdentical(a, d, k);
  }
  EXPECT_EQ(fused_from_adam.fused_steps(), 13u) << "Adam's loaded state became the flat buffers";
}

}  // namespace
}  // namespace pse::learner
