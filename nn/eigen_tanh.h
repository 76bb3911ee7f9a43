// tanh for the LibTorch networks, computed as the Eigen inference path
// computes it (Eigen's vectorised rational approximation for float, within
// 3e-7 of std::tanh), with its gradient also in Eigen (first derivatives
// only: the backward is not itself differentiable). LibTorch 1.13's own
// float tanh (Sleef, 1 ulp) took 18 % of the learner's CPU on navigation, 8×
// Eigen's time per element, and its tanh_backward about as long again.
// Includes LibTorch.
#pragma once

#include <torch/torch.h>

namespace pse::nn {

// Elementwise tanh with tanh's gradient, (1 − y²)·grad. Contiguous float32 on
// the CPU takes the Eigen path; any other tensor goes to torch::tanh.
torch::Tensor EigenTanh(const torch::Tensor& x);

}  // namespace pse::nn
