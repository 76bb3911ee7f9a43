// Eigen ↔ LibTorch for learner code: Eigen matrices are column-major, torch
// tensors row-major; every conversion copies. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <Eigen/Core>

namespace pse::learner {

torch::Tensor ToTensor(const Eigen::MatrixXf& m);  // rows × cols.
torch::Tensor ToTensor(const Eigen::VectorXf& v);  // size.
Eigen::VectorXf ToVector(const torch::Tensor& t);  // Any shape, flattened.
Eigen::MatrixXf ToMatrix(const torch::Tensor& t);  // A 2-D tensor.

}  // namespace pse::learner
