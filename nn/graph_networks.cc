#include "nn/graph_networks.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "core/error.h"

namespace pse::nn {
namespace {

// Conventions of the C4 layers. A regular feature v ∈ R⁴ transforms under the
// generator g as (g·v)[k] = v[k−1] (torch::roll by +1); a plain image as
// torch::rot90(·, 1) over its last two axes; a vector as (x, y) → (−y, x).
// A map A: reg → reg commutes with g iff A[k][l] depends on l − k only, which
// is what stacking roll(θ, k) over k builds; convolution filters add rot90^k
// of the spatial axes (P4 group convolution, Cohen & Welling 2016).
constexpr int kGroup = 4;

void Fail(const std::string& what) { throw Error("graph networks: " + what); }

std::string List(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + std::to_string(v[i]);
  return "[" + s + "]";
}

// N(0, 2/fan_in): He initialisation, as the reference's "he" coefficient init.
torch::Tensor He(torch::IntArrayRef shape, int64_t fan_in) {
  return torch::randn(shape) * std::sqrt(2.0 / static_cast<double>(fan_in));
}

// One invariant bias per regular channel, repeated over its 4 group elements.
torch::Tensor RegularBias(const torch::Tensor& b) { return b.unsqueeze(1).expand({b.size(0), kGroup}).reshape({-1}); }

// θ (out, in, 4) → the (out·4) × (in·4) block-circulant matrix, W[(o,k),(i,l)] = θ[o,i,l−k].
torch::Tensor RegularToRegular(const torch::Tensor& theta) {
  std::vector<torch::Tensor> rows;
  for (int k = 0; k < kGroup; ++k) rows.push_back(torch::roll(theta, k, 2));
  return torch::stack(rows, 1).reshape({theta.size(0) * kGroup, theta.size(1) * kGroup});
}

// A constrained weight as one signed gather from its free coefficients:
// W = sign ⊙ p[index], p the inputs flattened and joined. Every C4 weight is
// such a map (turned, rolled and negated copies of coefficients), which the
// recipes above build in dozens of small operations, and as many autograd
// nodes, at every forward; the gather builds the same values in one, and its
// backward is one index_add. The map is found once, by running the recipe on
// inputs that hold their own (1-based) flat indices.
class SignedGather {
 public:
  using Recipe = std::function<torch::Tensor(const std::vector<torch::Tensor>&)>;
  SignedGather() = default;
  SignedGather(const std::vector<torch::Tensor>& inputs, const Recipe& recipe) {
    std::vector<torch::Tensor> numbered;
    int64_t next = 1;
    for (const torch::Tensor& t : inputs) {
      numbered.push_back(torch::arange(next, next + t.numel(), torch::kFloat64).view(t.sizes()));
      next += t.numel();
    }
    torch::Tensor w;
    {
      torch::NoGradGuard no_grad;
      w = recipe(numbered);
    }
    if (!(w != 0).all().item<bool>()) Fail("internal: a C4 weight entry is not a signed copy of one coefficient");
    shape_ = w.sizes().vec();
    index_ = (w.abs() - 1).reshape({-1}).to(torch::kLong);
    negated_ = (w < 0).any().item<bool>();
    if (negated_) sign_ = w.sign().reshape(shape_).to(torch::kFloat32);
  }

  torch::Tensor operator()(const std::vector<torch::Tensor>& inputs) const {
    std::vector<torch::Tensor> flat;
    for (const torch::Tensor& t : inputs) flat.push_back(t.reshape({-1}));
    torch::Tensor w = (flat.size() > 1 ? torch::cat(flat) : flat[0]).index_select(0, index_).view(shape_);
    return negated_ ? w * sign_ : w;
  }

 private:
  torch::Tensor index_, sign_;
  std::vector<int64_t> shape_;
  bool negated_ = false;
};

// Lifting (in = 0: one plain image channel) or group convolution, stride s,
// no padding: C4 → C4 exactly when (input side − kernel) is a multiple of s.
class C4ConvImpl : public torch::nn::Module {
 public:
  C4ConvImpl(int in_channels, int out_channels, int kernel, int stride) : lifting_(in_channels == 0), stride_(stride) {
    const int64_t fan_in = lifting_ ? kernel * kernel : in_channels * kGroup * kernel * kernel;
    filter_ = register_parameter("filter", lifting_ ? He({out_channels, 1, kernel, kernel}, fan_in)
                                                    : He({out_channels, in_channels, kGroup, kernel, kernel}, fan_in));
    bias_ = register_parameter("bias", He({out_channels}, fan_in));
    weight_ = SignedGather({filter_}, [this](const std::vector<torch::Tensor>& p) { return Recipe(p[0], lifting_); });
  }

  torch::Tensor forward(const torch::Tensor& x) {
    return ConvolveUnpadded(x, weight_({filter_}), RegularBias(bias_), stride_);
  }

 private:
  // Output element k: the filter turned by k and, on a group input, its group
  // axis rolled by k; then (g·x) gives out'[k] = rot90(out[k−1]).
  static torch::Tensor Recipe(const torch::Tensor& filter, bool lifting) {
    std::vector<torch::Tensor> turned;
    for (int k = 0; k < kGroup; ++k) {
      turned.push_back(lifting ? torch::rot90(filter, k, {2, 3}) : torch::rot90(torch::roll(filter, k, 2), k, {3, 4}));
    }
    const torch::Tensor w = torch::stack(turned, 1);  // (out, 4, in[, 4], K, K).
    return w.reshape({filter.size(0) * kGroup, lifting ? 1 : filter.size(1) * kGroup, filter.size(-2), filter.size(-1)});
  }

  bool lifting_;
  int stride_;
  torch::Tensor filter_, bias_;
  SignedGather weight_;
};
TORCH_MODULE(C4Conv);

// One message-passing map: [h_i (in·4) | Σ w·Δx (2) | Σ w·h_j (in·4)] → out regular
// channels. As the reference, the position vector is paired with every input
// channel (its own 2 coefficients per channel pair, 4 + 2 + 4 per pair), so the
// coefficients acting on it are sums over input channels.
class C4MessageLinearImpl : public torch::nn::Module {
 public:
  C4MessageLinearImpl(int in_channels, int out_channels) {
    const int64_t fan_in = in_channels * (2 * kGroup + 2);
    self_ = register_parameter("self", He({out_channels, in_channels, kGroup}, fan_in));
    vec_ = register_parameter("vec", He({out_channels, in_channels, 2}, fan_in));
    agg_ = register_parameter("agg", He({out_channels, in_channels, kGroup}, fan_in));
    bias_ = register_parameter("bias", He({out_channels}, fan_in));
    weight_ = SignedGather({self_, vec_.sum(1), agg_},
                           [](const std::vector<torch::Tensor>& p) { return Recipe(p[0], p[1], p[2]); });
  }

  torch::Tensor forward(const torch::Tensor& x) {
    return torch::linear(x, weight_({self_, vec_.sum(1), agg_}), RegularBias(bias_));
  }

 private:
  // [self; (a, b) per output channel; agg] → the layer's weight. Vector →
  // regular maps commuting with g: rows M[k] = M[0]·R90^−k, M[0] = (a, b) free.
  static torch::Tensor Recipe(const torch::Tensor& self, const torch::Tensor& ab, const torch::Tensor& agg) {
    const torch::Tensor a = ab.select(1, 0), b = ab.select(1, 1);
    const torch::Tensor m0 = torch::stack({a, b}, 1), m1 = torch::stack({-b, a}, 1);
    const torch::Tensor vec = torch::stack({m0, m1, -m0, -m1}, 1).reshape({-1, 2});
    return torch::cat({RegularToRegular(self), vec, RegularToRegular(agg)}, 1);
  }

  torch::Tensor self_, vec_, agg_, bias_;
  SignedGather weight_;
};
TORCH_MODULE(C4MessageLinear);

// Regular channels → [stay, move 1..4] (policy: stay invariant, the moves a
// regular representation) or → one invariant (value).
class C4HeadImpl : public torch::nn::Module {
 public:
  C4HeadImpl(int in_channels, bool moves, double scale) {
    const int64_t fan_in = in_channels * kGroup;
    invariant_ = register_parameter("invariant", He({in_channels}, fan_in) * scale);
    if (moves) moves_ = register_parameter("moves", He({in_channels, kGroup}, fan_in) * scale);
    bias_ = register_parameter("bias", He({moves ? 2 : 1}, fan_in) * scale);
    if (moves) {
      weight_ = SignedGather({invariant_, moves_}, [](const std::vector<torch::Tensor>& p) {
        return torch::cat({Invariant(p[0]), RegularToRegular(p[1].unsqueeze(0))}, 0);
      });
      // Stay's bias, and one bias shared by the four moves.
      bias_map_ = SignedGather({bias_}, [](const std::vector<torch::Tensor>& p) {
        return torch::cat({p[0].slice(0, 0, 1), p[0].slice(0, 1, 2).expand({kGroup})});
      });
    } else {
      weight_ = SignedGather({invariant_}, [](const std::vector<torch::Tensor>& p) { return Invariant(p[0]); });
    }
  }

  torch::Tensor forward(const torch::Tensor& x) {
    if (!moves_.defined()) return torch::linear(x, weight_({invariant_}), bias_);
    return torch::linear(x, weight_({invariant_, moves_}), bias_map_({bias_}));
  }

 private:
  // One weight per regular channel, the same for its 4 group elements: (1, in·4).
  static torch::Tensor Invariant(const torch::Tensor& w) {
    return w.unsqueeze(0).unsqueeze(2).expand({1, w.size(0), kGroup}).reshape({1, -1});
  }

  torch::Tensor invariant_, moves_, bias_;
  SignedGather weight_, bias_map_;
};
TORCH_MODULE(C4Head);

// Message weights (B, N, N): w[b,i,j] = 1/deg(j) if j ≠ i is within the radius,
// else 0. rel[b,i,j] = x_j − x_i in cells. Compared in double on the squared
// distance, with a margin, so a pair exactly at the radius (3√2: offset (3, 3))
// never connects whatever the rounding of the radius.
torch::Tensor MessageWeights(const torch::Tensor& rel, double radius) {
  const double r2 = radius * radius;
  const torch::Tensor d2 = rel.to(torch::kFloat64).square().sum(-1);
  const torch::Tensor adjacency = (d2 < r2 - 1e-9 * std::max(1.0, r2)).to(rel.dtype());
  const torch::Tensor degree = adjacency.sum(1, /*keepdim=*/true);  // deg(j) ≥ 1: the self-loop.
  const int64_t n = rel.size(1);
  return adjacency / degree * (1 - torch::eye(n, rel.options()));
}

// Registers the owner's "head": MPN's Linear or EQ-MPN's C4 head, policy or value.
torch::nn::AnyModule MakeHead(torch::nn::Module& owner, const GraphNetOptions& o, int features, bool policy) {
  if (o.equivariant) {
    return torch::nn::AnyModule(
        owner.register_module("head", C4Head(features / kGroup, policy, policy ? o.policy_head_scale : 1.0)));
  }
  auto head = owner.register_module("head", torch::nn::Linear(features, policy ? o.num_actions : 1));
  if (policy) {  // PyTorch's default init, scaled.
    torch::NoGradGuard no_grad;
    head->weight.mul_(o.policy_head_scale);
    head->bias.mul_(o.policy_head_scale);
  }
  return torch::nn::AnyModule(head);
}

}  // namespace

torch::Tensor ConvolveUnpadded(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                               int stride) {
  if (x.size(2) != weight.size(2) || x.size(3) != weight.size(3)) return torch::conv2d(x, weight, bias, stride);
  return torch::linear(x.flatten(1), weight.flatten(1), bias).view({x.size(0), weight.size(0), 1, 1});
}

void ValidateGraphNetOptions(const GraphNetOptions& o) {
  if (o.agents < 1) Fail("agents must be ≥ 1, got " + std::to_string(o.agents));
  if (o.image_side < 1) Fail("image_side must be ≥ 1, got " + std::to_string(o.image_side));
  if (o.num_actions < 1) Fail("num_actions must be ≥ 1, got " + std::to_string(o.num_actions));
  if (o.channels.empty() || o.channels.size() != o.kernels.size() || o.channels.size() != o.strides.size()) {
    Fail("channels " + List(o.channels) + ", kernels " + List(o.kernels) + " and strides " + List(o.strides) +
         " must be non-empty and of one length");
  }
  if (!(o.comm_radius > 0)) Fail("comm_radius must be > 0");
  if (!std::isfinite(o.position_scale)) Fail("position_scale must be finite");
  if (!std::isfinite(o.policy_head_scale)) Fail("policy_head_scale must be finite");
  if (o.equivariant) {
    if (o.image_side % 2 == 0) {
      Fail("EQ-MPN needs an odd image side (rotations about the centre pixel), got " + std::to_string(o.image_side));
    }
    if (o.num_actions != 5) Fail("EQ-MPN's action representation has 5 actions, got " + std::to_string(o.num_actions));
  }
  int side = o.image_side;
  for (size_t l = 0; l < o.channels.size(); ++l) {
    const std::string layer = "conv layer " + std::to_string(l) + ": ";
    if (o.channels[l] < 1 || o.kernels[l] < 1 || o.strides[l] < 1) Fail(layer + "sizes must be ≥ 1");
    if (o.equivariant && o.channels[l] % 2 != 0) {
      Fail(layer + "EQ-MPN needs even channels (halved), got " + std::to_string(o.channels[l]));
    }
    if (o.kernels[l] > side) {
      Fail(layer + "kernel " + std::to_string(o.kernels[l]) + " does not fit the " + std::to_string(side) + "-pixel input");
    }
    if (o.equivariant && (side - o.kernels[l]) % o.strides[l] != 0) {
      Fail(layer + "EQ-MPN needs (input " + std::to_string(side) + " − kernel " + std::to_string(o.kernels[l]) +
           ") divisible by the stride " + std::to_string(o.strides[l]) + " so that the sampling grid is rotation-symmetric");
    }
    side = (side - o.kernels[l]) / o.strides[l] + 1;
  }
  for (size_t r = 0; r < o.message_sizes.size(); ++r) {
    const int m = o.message_sizes[r];
    if (m < 1 || (o.equivariant && m % 2 != 0)) {
      Fail("message_sizes[" + std::to_string(r) + "] must be ≥ 1" + (o.equivariant ? " and even" : "") + ", got " +
           std::to_string(m));
    }
  }
}

GraphEncoderImpl::GraphEncoderImpl(const GraphNetOptions& options) : options_(options) {
  ValidateGraphNetOptions(options_);
  const bool eq = options_.equivariant;
  // EQ-MPN: n channels become n/2 regular ones (2n numbers), as the reference (÷√|G|).
  int in = eq ? 0 : 1;
  for (size_t l = 0; l < options_.channels.size(); ++l) {
    const std::string name = "conv" + std::to_string(l);
    const int out = eq ? options_.channels[l] / 2 : options_.channels[l];
    if (eq) {
      convs_.emplace_back(register_module(name, C4Conv(in, out, options_.kernels[l], options_.strides[l])));
    } else {
      convs_.emplace_back(register_module(
          name, torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, options_.kernels[l]).stride(options_.strides[l]))));
    }
    in = out;
  }
  for (size_t r = 0; r < options_.message_sizes.size(); ++r) {
    const std::string name = "mp" + std::to_string(r);
    const int out = eq ? options_.message_sizes[r] / 2 : options_.message_sizes[r];
    if (eq) {
      rounds_.emplace_back(register_module(name, C4MessageLinear(in, out)));
    } else {
      rounds_.emplace_back(register_module(name, torch::nn::Linear(2 * in + 2, out)));
    }
    in = out;
  }
  features_ = eq ? in * kGroup : in;
}

torch::Tensor GraphEncoderImpl::forward(torch::Tensor obs) {
  const int64_t n = options_.agents, side = options_.image_side, pixels = side * side;
  if (obs.dim() != 2 || obs.size(1) != pixels + 2 || obs.size(0) == 0 || obs.size(0) % n != 0) {
    Fail("obs must be (B·" + std::to_string(n) + ") × " + std::to_string(pixels + 2) + " (a " + std::to_string(side) +
         "² image and (x, y) per drone row), got " + c10::str(obs.sizes()));
  }
  if (!obs.is_floating_point()) Fail("obs must be a floating-point tensor");
  const int64_t rows = obs.size(0), batch = rows / n;

  torch::Tensor x = obs.narrow(1, 0, pixels).reshape({rows, 1, side, side});
  for (size_t l = 0; l < convs_.size(); ++l) {
    if (options_.equivariant) {
      x = torch::relu(convs_[l].forward(x));
    } else {
      const torch::nn::Conv2d& conv = convs_[l].get<torch::nn::Conv2d>();
      x = torch::relu(ConvolveUnpadded(x, conv->weight, conv->bias, options_.strides[l]));
    }
  }
  x = x.amax({2, 3}).view({batch, n, -1});  // Keeps EQ-MPN's group axis.

  const torch::Tensor pos = obs.narrow(1, pixels, 2).reshape({batch, n, 2});
  const torch::Tensor rel = pos.unsqueeze(1) - pos.unsqueeze(2);  // [b,i,j] = x_j − x_i (not wrapped, as the reference).
  const torch::Tensor weights = MessageWeights(rel, options_.comm_radius);
  // Positions do not change between rounds: one aggregated offset for all.
  const torch::Tensor offsets = (weights.unsqueeze(-1) * rel * options_.position_scale).sum(2);
  for (auto& round : rounds_) {
    const torch::Tensor in = torch::cat({x, offsets, torch::bmm(weights, x)}, -1).view({rows, -1});
    x = torch::relu(round.forward(in)).view({batch, n, -1});
  }
  return x.reshape({rows, -1});
}

GraphPolicyImpl::GraphPolicyImpl(const GraphNetOptions& options) {
  encoder_ = register_module("encoder", GraphEncoder(options));
  head_ = MakeHead(*this, options, encoder_->feature_size(), /*policy=*/true);
}

torch::Tensor GraphPolicyImpl::forward(torch::Tensor obs) { return head_.forward(encoder_(obs)); }

GraphValueImpl::GraphValueImpl(const GraphNetOptions& options) {
  encoder_ = register_module("encoder", GraphEncoder(options));
  head_ = MakeHead(*this, options, encoder_->feature_size(), /*policy=*/false);
}

torch::Tensor GraphValueImpl::forward(torch::Tensor obs) { return head_.forward(encoder_(obs)); }

}  // namespace pse::nn
