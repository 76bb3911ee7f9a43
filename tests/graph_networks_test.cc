// MPN and EQ-MPN (nn/graph_networks.h): C4 equivariance of EQ-MPN and its
// absence in MPN, shapes, input and option errors, determinism, parameter
// counts, and that messages reach only drones within the radius.
#include <gtest/gtest.h>

#include <cstdio>

#include <string>

#include "core/error.h"
#include "nn/graph_networks.h"

namespace pse {
namespace {

constexpr int kAgents = 3;

nn::GraphNetOptions Options(int h, bool equivariant) {
  nn::GraphNetOptions o;
  o.agents = kAgents;
  o.image_side = 3 * h;
  o.equivariant = equivariant;
  return o;
}

// Random 0/1 images and integer cells in [−m, m]², m = (h−1)/2.
torch::Tensor RandomObs(int64_t batch, int h) {
  const int64_t s = 3 * h, m = (h - 1) / 2;
  const torch::Tensor images = torch::randint(0, 2, {batch * kAgents, s * s});
  const torch::Tensor cells = torch::randint(-m, m + 1, {batch * kAgents, 2});
  return torch::cat({images, cells}, 1).to(torch::kFloat32);
}

// g^k on every row: image rot90 k times, (x, y) → (−y, x) k times.
torch::Tensor Rotate(const torch::Tensor& obs, int k, int side) {
  const int64_t rows = obs.size(0);
  torch::Tensor image = obs.narrow(1, 0, side * side).reshape({rows, side, side});
  image = torch::rot90(image, k, {1, 2}).reshape({rows, side * side});
  torch::Tensor x = obs.select(1, side * side), y = obs.select(1, side * side + 1);
  for (int i = 0; i < k; ++i) {
    torch::Tensor nx = -y;
    y = x;
    x = nx;
  }
  return torch::cat({image, x.unsqueeze(1), y.unsqueeze(1)}, 1);
}

// map^k: stay fixed, the moves 1 → 2 → 3 → 4 → 1 cycled k times.
int ActionAfter(int a, int k) { return a == 0 ? 0 : 1 + (a - 1 + k) % 4; }

// max |π(g^k·o)[map^k[a]] − π(o)[a]| over rows and actions (softmax probabilities).
double PolicyError(nn::GraphPolicy& policy, const torch::Tensor& obs, int k, int side, bool permute = true) {
  torch::NoGradGuard no_grad;
  const torch::Tensor p = torch::softmax(policy(obs), 1);
  const torch::Tensor q = torch::softmax(policy(Rotate(obs, k, side)), 1);
  double worst = 0;
  for (int a = 0; a < 5; ++a) {
    const int b = permute ? ActionAfter(a, k) : a;
    worst = std::max(worst, (q.select(1, b) - p.select(1, a)).abs().max().item<double>());
  }
  return worst;
}

// max |V(g^k·o) − V(o)|, relative to the values' size (at least 1): float32
// sums in another order differ by a few ulps of what they add up to.
double ValueError(nn::GraphValue& value, const torch::Tensor& obs, int k, int side) {
  torch::NoGradGuard no_grad;
  const torch::Tensor v = value(obs);
  const double scale = std::max(1.0, v.abs().max().item<double>());
  return (value(Rotate(obs, k, side)) - v).abs().max().item<double>() / scale;
}

int64_t Count(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

TEST(GraphNetworksTest, EqMpnIsExactlyC4Equivariant) {
  torch::manual_seed(1);
  for (int h : {5, 7}) {
    for (double head_scale : {0.01, 1.0}) {
      nn::GraphNetOptions o = Options(h, true);
      o.policy_head_scale = head_scale;
      nn::GraphPolicy policy(o);
      nn::GraphValue value(o);
      const torch::Tensor obs = RandomObs(16, h);
      for (int k = 1; k <= 3; ++k) {
        SCOPED_TRACE("h=" + std::to_string(h) + " head scale " + std::to_string(head_scale) + " k=" + std::to_string(k));
        const double pi = PolicyError(policy, obs, k, 3 * h), v = ValueError(value, obs, k, 3 * h);
        std::printf("EQ-MPN h=%d head scale %g, %d quarter turns: |π(g·o) − g·π(o)| %.2g, |V(g·o) − V(o)| / |V| %.2g\n",
                    h, head_scale, k, pi, v);
        EXPECT_LT(pi, 1e-6);
        EXPECT_LT(v, 1e-6);
        // Not vacuous: the probabilities do move with the rotation.
        if (head_scale == 1.0) {
          EXPECT_GT(PolicyError(policy, obs, k, 3 * h, /*permute=*/false), 1e-3);
        }
      }
    }
  }
}

TEST(GraphNetworksTest, ConvolutionsAsMatrixProductsEqualConv2d) {
  torch::manual_seed(3);
  for (int side : {5, 7}) {  // 5: the kernel covers the input (one matrix product); 7: conv2d itself.
    for (int stride : {1, 2}) {
      const torch::Tensor x = torch::randn({6, 3, side, side}, torch::requires_grad());
      const torch::Tensor w = torch::randn({4, 3, 5, 5}, torch::requires_grad());
      const torch::Tensor b = torch::randn({4}, torch::requires_grad());
      const torch::Tensor ours = nn::ConvolveUnpadded(x, w, b, stride), theirs = torch::conv2d(x, w, b, stride);
      ASSERT_EQ(ours.sizes(), theirs.sizes());
      EXPECT_TRUE(torch::allclose(ours, theirs, 1e-5, 1e-5)) << "side " << side << " stride " << stride;
      const auto g_ours = torch::autograd::grad({ours.square().sum()}, {x, w, b});
      const auto g_theirs = torch::autograd::grad({theirs.square().sum()}, {x, w, b});
      for (size_t k = 0; k < g_ours.size(); ++k) {
        EXPECT_TRUE(torch::allclose(g_ours[k], g_theirs[k], 1e-4, 1e-4)) << "gradient " << k << ", side " << side;
      }
    }
  }
}

TEST(GraphNetworksTest, MpnFailsTheSameCheck) {
  torch::manual_seed(2);
  for (int h : {5, 7}) {
    nn::GraphPolicy policy(Options(h, false));
    nn::GraphValue value(Options(h, false));
    const torch::Tensor obs = RandomObs(16, h);
    for (int k = 1; k <= 3; ++k) {
      SCOPED_TRACE("h=" + std::to_string(h) + " k=" + std::to_string(k));
      EXPECT_GT(PolicyError(policy, obs, k, 3 * h), 1e-5);
      EXPECT_GT(ValueError(value, obs, k, 3 * h), 1e-5);
    }
  }
}

TEST(GraphNetworksTest, OutputShapes) {
  torch::manual_seed(3);
  for (int h : {5, 7}) {
    for (bool eq : {false, true}) {
      nn::GraphPolicy policy(Options(h, eq));
      nn::GraphValue value(Options(h, eq));
      const torch::Tensor obs = RandomObs(4, h);
      EXPECT_EQ(policy(obs).sizes(), (std::vector<int64_t>{4 * kAgents, 5}));
      EXPECT_EQ(value(obs).sizes(), (std::vector<int64_t>{4 * kAgents, 1}));
    }
  }
  // No message rounds: the heads read the pooled CNN features.
  nn::GraphNetOptions o = Options(5, true);
  o.message_sizes.clear();
  nn::GraphPolicy policy(o);
  EXPECT_EQ(policy(RandomObs(2, 5)).sizes(), (std::vector<int64_t>{2 * kAgents, 5}));
  EXPECT_LT(PolicyError(policy, RandomObs(2, 5), 1, 15), 1e-5);
}

TEST(GraphNetworksTest, WrongInputShapeThrows) {
  for (bool eq : {false, true}) {
    nn::GraphPolicy policy(Options(5, eq));
    nn::GraphValue value(Options(5, eq));
    for (const auto& bad : {torch::zeros({6, 15 * 15}), torch::zeros({5, 15 * 15 + 2}), torch::zeros({0, 15 * 15 + 2}),
                            torch::zeros({15 * 15 + 2})}) {
      EXPECT_THROW(policy(bad), Error);
      EXPECT_THROW(value(bad), Error);
    }
    try {
      policy(torch::zeros({6, 100}));
      ADD_FAILURE() << "no throw";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("obs must be (B·3) × 227"), std::string::npos) << e.what();
    }
  }
}

TEST(GraphNetworksTest, OptionsThatCannotWorkThrow) {
  auto throws = [](nn::GraphNetOptions o, const std::string& needle) {
    try {
      nn::GraphPolicy policy(o);
      ADD_FAILURE() << "no throw for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  nn::GraphNetOptions o = Options(5, true);
  o.image_side = 16;
  throws(o, "odd image side");
  o = Options(5, true);
  o.kernels = {7, 6};  // 15 → 5 pixels, then a 6-pixel kernel.
  throws(o, "does not fit");
  o = Options(5, true);
  o.kernels = {6, 3};  // (15 − 6) is odd: stride 2 breaks rotation alignment.
  throws(o, "divisible by the stride");
  o = Options(5, true);
  o.channels = {15, 32};
  throws(o, "even channels");
  o = Options(5, true);
  o.message_sizes = {64, 33};
  throws(o, "message_sizes[1]");
  o = Options(5, true);
  o.num_actions = 4;
  throws(o, "5 actions");
  o = Options(5, false);
  o.strides = {2};
  throws(o, "one length");
  o = Options(5, false);
  o.comm_radius = 0;
  throws(o, "comm_radius");
  // MPN has no alignment constraint: an even image and a misaligned stride are fine.
  o = Options(5, false);
  o.image_side = 16;
  o.kernels = {6, 3};
  EXPECT_NO_THROW(nn::GraphPolicy{o});
}

TEST(GraphNetworksTest, SameSeedSameParameters) {
  for (bool eq : {false, true}) {
    torch::manual_seed(11);
    nn::GraphPolicy a(Options(5, eq));
    nn::GraphValue va(Options(5, eq));
    torch::manual_seed(11);
    nn::GraphPolicy b(Options(5, eq));
    nn::GraphValue vb(Options(5, eq));
    const auto pa = a->named_parameters(), pb = b->named_parameters();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) {
      EXPECT_EQ(pa[i].key(), pb[i].key());
      EXPECT_TRUE(torch::equal(pa[i].value(), pb[i].value())) << pa[i].key();
    }
    for (size_t i = 0; i < va->parameters().size(); ++i) {
      EXPECT_TRUE(torch::equal(va->parameters()[i], vb->parameters()[i]));
    }
    // Snapshots hold parameters only: nothing may live in a buffer.
    EXPECT_TRUE(a->buffers().empty());
    EXPECT_TRUE(va->buffers().empty());
    // And the outputs agree (no hidden state built from another RNG).
    const torch::Tensor obs = RandomObs(2, 5);
    EXPECT_TRUE(torch::equal(a(obs), b(obs)));
  }
}

TEST(GraphNetworksTest, ParameterCounts) {
  for (int h : {5, 7}) {
    // MPN: convs 800 + 12832, rounds 4288 + 8384; heads 325 / 65.
    EXPECT_EQ(Count(*nn::GraphPolicy(Options(h, false))), 26629);
    EXPECT_EQ(Count(*nn::GraphValue(Options(h, false))), 26369);
    // EQ-MPN: convs 400 + 12816, rounds 5152 + 10272; heads 162 / 33.
    EXPECT_EQ(Count(*nn::GraphPolicy(Options(h, true))), 28802);
    EXPECT_EQ(Count(*nn::GraphValue(Options(h, true))), 28673);
  }
  nn::GraphPolicy policy(Options(5, true));
  std::vector<std::string> names;
  for (const auto& p : policy->named_parameters()) names.push_back(p.key());
  EXPECT_EQ(names, (std::vector<std::string>{"encoder.conv0.filter", "encoder.conv0.bias", "encoder.conv1.filter",
                                             "encoder.conv1.bias", "encoder.mp0.self", "encoder.mp0.vec",
                                             "encoder.mp0.agg", "encoder.mp0.bias", "encoder.mp1.self", "encoder.mp1.vec",
                                             "encoder.mp1.agg", "encoder.mp1.bias", "head.invariant", "head.moves",
                                             "head.bias"}));
}

// Sample with drones at the given cells (h = 7) and random images.
torch::Tensor ObsAt(const std::vector<std::pair<int, int>>& cells) {
  torch::Tensor obs = RandomObs(1, 7);
  for (int i = 0; i < kAgents; ++i) {
    obs[i][21 * 21] = cells[i].first;
    obs[i][21 * 21 + 1] = cells[i].second;
  }
  return obs;
}

// Output rows after drone `j`'s image is replaced by another random one.
torch::Tensor WithNewImage(const torch::Tensor& obs, int j) {
  torch::Tensor out = obs.clone();
  out[j].narrow(0, 0, 21 * 21).copy_(1 - out[j].narrow(0, 0, 21 * 21));
  return out;
}

TEST(GraphNetworksTest, MessagesReachOnlyDronesWithinTheRadius) {
  torch::manual_seed(5);
  torch::NoGradGuard no_grad;
  for (bool eq : {false, true}) {
    SCOPED_TRACE(eq ? "EQ-MPN" : "MPN");
    nn::GraphPolicy policy(Options(7, eq));
    nn::GraphValue value(Options(7, eq));
    auto changed = [&](const torch::Tensor& a, const torch::Tensor& b, int row) {
      return (policy(a)[row] - policy(b)[row]).abs().max().item<double>() +
             (value(a)[row] - value(b)[row]).abs().max().item<double>();
    };
    // Drone 1 at offset (3, 3) from drone 0 — exactly 3√2, the radius: not
    // connected; drone 2 at (−3, −3), as far from 0 and further from 1.
    torch::Tensor apart = ObsAt({{0, 0}, {3, 3}, {-3, -3}});
    EXPECT_EQ(changed(apart, WithNewImage(apart, 1), 0), 0.0);
    EXPECT_EQ(changed(apart, WithNewImage(apart, 2), 0), 0.0);
    EXPECT_EQ(changed(apart, WithNewImage(apart, 0), 1), 0.0);
    // Drone 1 at (3, 2): √13 < 3√2, connected (drone 2 still alone).
    torch::Tensor near = ObsAt({{0, 0}, {3, 2}, {-3, -3}});
    EXPECT_GT(changed(near, WithNewImage(near, 1), 0), 1e-6);
    EXPECT_GT(changed(near, WithNewImage(near, 0), 1), 1e-6);
    EXPECT_EQ(changed(near, WithNewImage(near, 1), 2), 0.0);
    // Two hops in two rounds: 2 — 0 — 1 with 2 and 1 out of range of each other.
    torch::Tensor chain = ObsAt({{0, 0}, {3, 0}, {-3, 0}});
    EXPECT_GT(changed(chain, WithNewImage(chain, 1), 2), 1e-6);
  }
}

TEST(GraphNetworksTest, SamplesInABatchAreIndependent) {
  torch::manual_seed(6);
  torch::NoGradGuard no_grad;
  for (bool eq : {false, true}) {
    nn::GraphPolicy policy(Options(5, eq));
    nn::GraphValue value(Options(5, eq));
    const torch::Tensor obs = RandomObs(3, 5);
    const torch::Tensor all = policy(obs), all_v = value(obs);
    for (int b = 0; b < 3; ++b) {
      const torch::Tensor one = obs.narrow(0, b * kAgents, kAgents);
      EXPECT_TRUE(torch::allclose(policy(one), all.narrow(0, b * kAgents, kAgents), 1e-5, 1e-6));
      EXPECT_TRUE(torch::allclose(value(one), all_v.narrow(0, b * kAgents, kAgents), 1e-5, 1e-6));
    }
  }
}

// 80 transitions × 3 drones, as the reference's MAPPO batch: forward and
// backward of policy and value reach every parameter with finite gradients.
// (Their cost is pse bench train's, on configs/wildlife.pbtxt.)
TEST(GraphNetworksTest, ForwardBackwardOnATrainingBatch) {
  torch::manual_seed(8);
  for (int h : {5, 7}) {
    for (bool eq : {false, true}) {
      nn::GraphPolicy policy(Options(h, eq));
      nn::GraphValue value(Options(h, eq));
      const torch::Tensor obs = RandomObs(80, h);
      policy->zero_grad();
      value->zero_grad();
      const torch::Tensor loss = torch::log_softmax(policy(obs), 1).select(1, 2).mean() + value(obs).square().mean();
      loss.backward();
      for (const auto& p : policy->named_parameters()) {
        ASSERT_TRUE(p.value().grad().defined()) << p.key();
        EXPECT_TRUE(torch::isfinite(p.value().grad()).all().item<bool>()) << p.key();
      }
    }
  }
}

}  // namespace
}  // namespace pse
