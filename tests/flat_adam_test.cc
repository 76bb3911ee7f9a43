// FlatAdam (learner/flat_adam.h) against torch::optim::Adam: the same
// parameters after every step, bit for bit, and states that load into each other.
#include "learner/flat_adam.h"

#include <gtest/gtest.h>

#include <sstream>

namespace pse::learner {
namespace {

// A network's worth of tensors: matrices, vectors, a scalar-like one.
std::vector<torch::Tensor> Parameters(uint64_t seed) {
  torch::manual_seed(seed);
  std::vector<torch::Tensor> ps;
  for (auto shape : std::vector<std::vector<int64_t>>{{64, 18}, {64}, {64}, {64}, {64, 64}, {64}, {5, 64}, {5}, {1}}) {
    ps.push_back(torch::randn(shape).requires_grad_());
  }
  return ps;
}

std::vector<torch::Tensor> Copies(const std::vector<torch::Tensor>& ps) {
  std::vector<torch::Tensor> out;
  for (const auto& p : ps) out.push_back(p.detach().clone().requires_grad_());
  return out;
}

// Gradients for step `k` (the same for both sets); tensor 3 gets none on every third step.
void SetGradients(std::vector<torch::Tensor>& ps, int k, bool skip_one) {
  torch::manual_seed(1000 + k);
  for (size_t i = 0; i < ps.size(); ++i) {
    torch::Tensor g = torch::randn(ps[i].sizes()) * (1 + 0.1 * k);
    ps[i].mutable_grad() = (skip_one && i == 3 && k % 3 == 0) ? torch::Tensor() : g;
  }
}

void ExpectBitIdentical(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, int step) {
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "tensor " << i << " at step " << step;
}

void SetLr(torch::optim::Optimizer& o, double lr) {
  for (auto& group : o.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
}

TEST(FlatAdamTest, StepsAsAdamDoesBitForBitAsRatesChange) {
  std::vector<torch::Tensor> plain = Parameters(1), flat = Copies(plain);
  const auto options = torch::optim::AdamOptions(7e-4).eps(1e-5);
  torch::optim::Adam adam(plain, options);
  FlatAdam fused(flat, options);
  for (int k = 1; k <= 60; ++k) {
    if (k == 20) {  // As mappo's RateOverride scales the rates for one update.
      SetLr(adam, 2.1e-3);
      SetLr(fused, 2.1e-3);
    }
    SetGradients(plain, k, false);
    SetGradients(flat, k, false);
    adam.step();
    fused.step();
    ExpectBitIdentical(plain, flat, k);
  }
  EXPECT_FALSE(torch::equal(plain[0], Parameters(1)[0])) << "the steps moved the parameters";
  EXPECT_EQ(fused.fused_steps(), 60u) << "every step ran on the flat buffers";
}

TEST(FlatAdamTest, ATensorWithoutAGradientIsLeftAloneAsAdamLeavesIt) {
  std::vector<torch::Tensor> plain = Parameters(2), flat = Copies(plain);
  torch::optim::Adam adam(plain, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(flat, torch::optim::AdamOptions(1e-3));
  for (int k = 1; k <= 30; ++k) {  // Its step count falls behind the others': those steps go to Adam.
    SetGradients(plain, k, true);
    SetGradients(flat, k, true);
    const torch::Tensor before = flat[3].detach().clone();
    adam.step();
    fused.step();
    ExpectBitIdentical(plain, flat, k);
    if (k % 3 == 0) {
      EXPECT_TRUE(torch::equal(flat[3], before)) << "step " << k;
    }
  }
  // Fused: steps 1 and 2, and every third (the others, without it, are at one count); the rest go to Adam.
  EXPECT_EQ(fused.fused_steps(), 12u);
}

TEST(FlatAdamTest, ItsStateLoadsIntoAdamAndAdamsIntoIt) {
  std::vector<torch::Tensor> a = Parameters(3), b = Copies(a);
  torch::optim::Adam adam(a, torch::optim::AdamOptions(1e-3));
  FlatAdam fused(b, torch::optim::AdamOptions(1e-3));
  for (int k = 1; k <= 10; ++k) {
    SetGradients(a, k, false);
    SetGradients(b, k, false);
    adam.step();
    fused.step();
  }
  // Swap states: each optimiser goes on from the other's save.
  std::stringstream fused_saved, adam_saved;
  {
    torch::serialize::OutputArchive out;
    fused.save(out);
    out.save_to(fused_saved);
    torch::serialize::OutputArchive out2;
    adam.save(out2);
    out2.save_to(adam_saved);
  }
  std::vector<torch::Tensor> c = Copies(b), d = Copies(a);
  torch::optim::Adam adam_from_fused(c, torch::optim::AdamOptions(1e-3));
  FlatAdam fused_from_adam(d, torch::optim::AdamOptions(1e-3));
  {
    torch::serialize::InputArchive in;
    in.load_from(fused_saved);
    adam_from_fused.load(in);
    torch::serialize::InputArchive in2;
    in2.load_from(adam_saved);
    fused_from_adam.load(in2);
  }
  for (int k = 11; k <= 20; ++k) {
    for (auto* ps : {&a, &b, &c, &d}) SetGradients(*ps, k, false);
    adam.step();
    fused.step();
    adam_from_fused.step();
    fused_from_adam.step();
    ExpectBitIdentical(a, b, k);
    ExpectBitIdentical(a, c, k);
    ExpectBitIdentical(a, d, k);
  }
  EXPECT_EQ(fused_from_adam.fused_steps(), 10u) << "Adam's loaded state became the flat buffers";
}

}  // namespace
}  // namespace pse::learner
