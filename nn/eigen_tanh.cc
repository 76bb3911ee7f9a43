#include "nn/eigen_tanh.h"

#include <Eigen/Core>

namespace pse::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

struct EigenTanhFunction : torch::autograd::Function<EigenTanhFunction> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x) {
    torch::Tensor y = torch::empty_like(x);  // x is contiguous (EigenTanh), and so is y.
    Eigen::Map<Eigen::ArrayXf>(y.data_ptr<float>(), y.numel()) =
        Eigen::Map<const Eigen::ArrayXf>(x.data_ptr<float>(), x.numel()).tanh();
    ctx->save_for_backward({y});
    return y;
  }
  // (1 − y²)·grad; at::tanh_backward took as long as the forward's matmuls.
  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const torch::Tensor y = ctx->get_saved_variables()[0], grad = grads[0].contiguous();  // float32, as y.
    torch::Tensor dx = torch::empty_like(y);
    const Eigen::Map<const Eigen::ArrayXf> yv(y.data_ptr<float>(), y.numel()), g(grad.data_ptr<float>(), grad.numel());
    Eigen::Map<Eigen::ArrayXf>(dx.data_ptr<float>(), dx.numel()) = g * (1.0f - yv.square());
    return {dx};
  }
};

}  // namespace

torch::Tensor EigenTanh(const torch::Tensor& x) {
  if (x.scalar_type() != torch::kFloat32 || !x.device().is_cpu() || !x.is_contiguous()) return torch::tanh(x);
  return EigenTanhFunction::apply(x);
}

}  // namespace pse::nn
