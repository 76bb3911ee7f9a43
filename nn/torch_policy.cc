#include "nn/torch_policy.h"

#include <torch/torch.h>

#include "core/error.h"
#include "nn/eigen_policy.h"
#include "nn/networks.h"

namespace pse::nn {

std::unique_ptr<Policy> MakePolicy(const proto::WeightsSnapshot& snapshot) {
  if (snapshot.spec().network() == proto::MLP) return std::make_unique<EigenPolicy>(EigenPolicy::FromSnapshot(snapshot));
  return std::make_unique<TorchPolicy>(snapshot);
}

struct TorchPolicy::Impl {
  Actor actor{nullptr};
};

TorchPolicy::TorchPolicy(const proto::WeightsSnapshot& snapshot)
    : impl_(std::make_unique<Impl>()), spec_(snapshot.spec()), version_(snapshot.version()) {
  impl_->actor = Actor(spec_);
  LoadModuleTensors(snapshot, "actor.", *impl_->actor);
  impl_->actor->eval();
}

TorchPolicy::~TorchPolicy() = default;

Eigen::MatrixXf TorchPolicy::Forward(const Eigen::Ref<const Eigen::MatrixXf>& obs) const {
  if (obs.cols() != static_cast<Eigen::Index>(spec_.obs_dim())) {
    throw Error("policy: observation has " + std::to_string(obs.cols()) + " values, the network takes " +
                std::to_string(spec_.obs_dim()));
  }
  torch::NoGradGuard no_grad;
  const RowMatrix rows = obs;  // LibTorch is row-major.
  const torch::Tensor in = torch::from_blob(const_cast<float*>(rows.data()), {rows.rows(), rows.cols()});
  const torch::Tensor out = impl_->actor->forward(in).contiguous();
  return Eigen::Map<const RowMatrix>(out.data_ptr<float>(), out.size(0), out.size(1));
}

Eigen::RowVectorXf TorchPolicy::log_std() const {
  const torch::Tensor s = impl_->actor->log_std();
  if (!s.defined()) return {};
  const torch::Tensor c = s.detach().contiguous();
  return Eigen::Map<const Eigen::RowVectorXf>(c.data_ptr<float>(), c.numel());
}

}  // namespace pse::nn
