// The message-passing networks of the wildlife-monitoring task (van der Pol et
// al., ICLR 2022; ../shared/wildlife.md §2): MPN, and EQ-MPN, its exactly
// C4-equivariant twin. Includes LibTorch: only learner code and tests include
// this header. Not thread-safe (LibTorch modules).
//
// Each drone's egocentric image goes through a CNN (weights shared by the
// drones) and a global spatial max-pool; then one message-passing round per
// entry of `message_sizes`, in which drone i hears every other drone j within
// `comm_radius` cells, weighted 1/deg(j) (deg counts j itself), the message
// being [relative position (x_j − x_i)·position_scale, features of j]; the new
// features are ReLU(Linear([h_i, Σ_{j≠i} w_ij·msg_ij])). The policy and the
// value each own such an encoder and add a head. EQ-MPN uses this same
// thresholded graph (the reference's EQ-MPN connects all pairs, weighted by
// distance), so the two networks differ only in equivariance.
//
// EQ-MPN (equivariant = true) keeps that structure with every feature a C4
// regular representation (4 numbers per channel, one per quarter turn) and
// every linear map constrained to commute with the group; under a quarter turn
// g (image rot90, position (x, y) → (−y, x)) the logits permute as actions do
// (stay fixed, moves 1→2→3→4→1) and the value is unchanged, exactly up to
// rounding. Its weights are built at every forward from free coefficients in
// closed form (rotated and rolled copies of one filter, circulant blocks), as
// one signed gather per weight whose index map is found at construction; so
// the module has parameters only, no buffers, and nothing random besides the
// initial coefficients (drawn from the global torch RNG like any module).
//
// Input layout (the environment's): obs is (B·N) × (S² + 2), rows grouped by
// state with the N drones contiguous (row b·N + i is drone i of sample b);
// columns [0, S²) the drone's image row-major, then its own cell (x, y) in
// centred grid coordinates. forward throws pse::Error on a wrong shape; the
// constructors throw pse::Error on options that cannot work.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace pse::nn {

struct GraphNetOptions {
  int agents = 3;                       // N drones.
  int image_side = 15;                  // S: the egocentric image is S×S (S = 3h).
  int num_actions = 5;                  // EQ-MPN: must be 5 (stay + 4 moves).
  std::vector<int> channels{16, 32};    // CNN channels (EQ-MPN: /2 C4-regular channels, as the reference).
  std::vector<int> kernels{7, 5};       // CNN kernel sides, no padding.
  std::vector<int> strides{2, 1};
  std::vector<int> message_sizes{64, 64};  // One message-passing round each (EQ-MPN: /2 regular channels).
  double comm_radius = 4.2426406871192848;  // Cells: i, j connect iff distance < this (3√2); ties do not.
  double position_scale = 2.0 / 21.0;       // Messages carry (x_j − x_i)·scale, as the reference.
  bool equivariant = false;             // false: MPN; true: EQ-MPN.
  double policy_head_scale = 0.01;      // Initial policy-head weights ×this: near-uniform first policy.
};

// conv2d without padding, as both networks' convolutions run it: where the
// kernel covers the whole input (one output pixel, the CNN's last layer on
// the 5 × 5 grid) as one matrix product, the same sum, which LibTorch 1.13's
// CPU convolution computes at twice the cost at these sizes.
torch::Tensor ConvolveUnpadded(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias,
                               int stride);

// Throws pse::Error naming the first option that cannot work (sizes that do
// not fit the image, EQ-MPN with an even image side, odd channel counts, a
// stride that breaks rotation alignment, num_actions ≠ 5, …).
void ValidateGraphNetOptions(const GraphNetOptions& options);

// CNN → spatial max-pool → message passing: (B·N) × (S²+2) → (B·N) × feature_size().
// EQ-MPN features are channel-major with the 4 group elements contiguous.
class GraphEncoderImpl : public torch::nn::Module {
 public:
  explicit GraphEncoderImpl(const GraphNetOptions& options);
  torch::Tensor forward(torch::Tensor obs);
  int feature_size() const { return features_; }
  const GraphNetOptions& options() const { return options_; }

 private:
  GraphNetOptions options_;
  std::vector<torch::nn::AnyModule> convs_;   // Each followed by ReLU.
  std::vector<torch::nn::AnyModule> rounds_;  // [h_i | Σ w·Δx | Σ w·h_j] → h_i', then ReLU.
  int features_ = 0;
};
TORCH_MODULE(GraphEncoder);

// Logits, (B·N) × num_actions. Parameters "encoder.*", "head.*".
class GraphPolicyImpl : public torch::nn::Module {
 public:
  explicit GraphPolicyImpl(const GraphNetOptions& options);
  torch::Tensor forward(torch::Tensor obs);

 private:
  GraphEncoder encoder_{nullptr};
  torch::nn::AnyModule head_;
};
TORCH_MODULE(GraphPolicy);

// Per-drone values, (B·N) × 1 (EQ-MPN: invariant). Parameters "encoder.*", "head.*".
class GraphValueImpl : public torch::nn::Module {
 public:
  explicit GraphValueImpl(const GraphNetOptions& options);
  torch::Tensor forward(torch::Tensor obs);

 private:
  GraphEncoder encoder_{nullptr};
  torch::nn::AnyModule head_;
};
TORCH_MODULE(GraphValue);

}  // namespace pse::nn
