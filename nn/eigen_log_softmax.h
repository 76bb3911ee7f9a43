// log_softmax over the last dimension of a 2-D tensor, for the learners'
// categorical terms (log-probabilities, entropy, the consistency KL), forward
// and backward in Eigen over the whole tensor at once (first derivatives
// only: the backward is not itself differentiable). LibTorch 1.13's CPU
// kernel vectorises along the softmax's dimension, which is the action count
// (navigation: 5), and took a fifth of the learner's CPU in a navigation
// service run (perf, forward and backward). Includes LibTorch.
#pragma once

#include <torch/torch.h>

namespace pse::nn {

// y = x − log Σ exp(x) per row, with its gradient dy − softmax(x) · Σ dy.
// Contiguous 2-D float32 CPU tensors take the Eigen path; others go to
// torch::log_softmax.
torch::Tensor EigenLogSoftmax(const torch::Tensor& x);

}  // namespace pse::nn
