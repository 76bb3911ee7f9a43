#include "nn/eigen_log_softmax.h"

#include <Eigen/Core>

namespace pse::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;
using Rows = Eigen::Map<Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ConstRows = Eigen::Map<const Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

ConstRows RowsOf(const torch::Tensor& t) { return ConstRows(t.data_ptr<float>(), t.size(0), t.size(1)); }

struct EigenLogSoftmaxFunction : torch::autograd::Function<EigenLogSoftmaxFunction> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x) {
    const ConstRows in = RowsOf(x);
    torch::Tensor y = torch::empty_like(x);
    Rows out(y.data_ptr<float>(), x.size(0), x.size(1));
    out = in.colwise() - in.rowwise().maxCoeff();  // Shifted by the row's largest: exp cannot overflow.
    out.colwise() -= out.exp().rowwise().sum().log();
    ctx->save_for_backward({y});
    return y;
  }
  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const torch::Tensor y = ctx->get_saved_variables()[0], dy_t = grads[0].contiguous();
    const ConstRows log_p = RowsOf(y), dy = RowsOf(dy_t);
    torch::Tensor dx = torch::empty_like(y);
    Rows(dx.data_ptr<float>(), y.size(0), y.size(1)) = dy - log_p.exp().colwise() * dy.rowwise().sum();
    return {dx};
  }
};

}  // namespace

torch::Tensor EigenLogSoftmax(const torch::Tensor& x) {
  if (x.dim() != 2 || x.scalar_type() != torch::kFloat32 || !x.device().is_cpu() || !x.is_contiguous() ||
      x.size(1) == 0) {
    return torch::log_softmax(x, -1);
  }
  return EigenLogSoftmaxFunction::apply(x);
}

}  // namespace pse::nn
