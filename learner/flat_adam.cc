#include "learner/flat_adam.h"

#include <cmath>
#include <optional>
#include <string>

namespace pse::learner {
namespace {

// Adam's key for a tensor's state (torch/csrc/api/src/optim/adam.cpp).
std::string StateKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

}  // namespace

FlatAdam::FlatAdam(const std::vector<torch::Tensor>& params, const torch::optim::AdamOptions& options)
    : torch::optim::Adam(params, options) {}

void FlatAdam::load(torch::serialize::InputArchive& archive) {
  torch::optim::Adam::load(archive);
  stale_ = true;
}

bool FlatAdam::Prepare(const std::vector<torch::Tensor>& live) {
  bool same = !stale_ && live.size() == params_.size();
  for (size_t i = 0; same && i < live.size(); ++i) same = live[i].unsafeGetTensorImpl() == params_[i].unsafeGetTensorImpl();
  if (same) return true;
  // New buffers: every tensor starts with Adam's state if it has one, else zeros
  // and step 0; all must be at one step to share the update's bias corrections.
  int64_t total = 0;
  std::optional<int64_t> steps;
  for (const torch::Tensor& p : live) {
    if (!p.is_contiguous() || p.scalar_type() != torch::kFloat32) return false;
    total += p.numel();
    auto it = state_.find(StateKey(p));
    const int64_t s = it == state_.end() ? 0 : static_cast<torch::optim::AdamParamState&>(*it->second).step();
    if (steps && *steps != s) return false;
    steps = s;
  }
  avg_ = torch::zeros({total});
  avg_sq_ = torch::zeros({total});
  denom_ = torch::empty({total});
  params_ = live;
  states_.clear();
  avg_views_.clear();
  denom_views_.clear();
  int64_t offset = 0;
  for (const torch::Tensor& p : live) {
    auto view = [&](const torch::Tensor& flat) { return flat.narrow(0, offset, p.numel()).view(p.sizes()); };
    const std::string key = StateKey(p);
    auto it = state_.find(key);
    if (it == state_.end()) {
      auto fresh = std::make_unique<torch::optim::AdamParamState>();
      fresh->step(0);
      it = state_.emplace(key, std::move(fresh)).first;
    }
    auto& state = static_cast<torch::optim::AdamParamState&>(*it->second);
    torch::Tensor avg = view(avg_), avg_sq = view(avg_sq_);
    if (state.exp_avg().defined()) avg.copy_(state.exp_avg());
    if (state.exp_avg_sq().defined()) avg_sq.copy_(state.exp_avg_sq());
    state.exp_avg(avg);  // Adam's state is now views into the buffers: what it saves, and steps.
    state.exp_avg_sq(avg_sq);
    states_.push_back(&state);
    avg_views_.push_back(avg);
    denom_views_.push_back(view(denom_));
    offset += p.numel();
  }
  stale_ = false;
  return true;
}

torch::Tensor FlatAdam::step(LossClosure closure) {
  if (closure != nullptr || param_groups().size() != 1) return torch::optim::Adam::step(closure);
  const auto& options = static_cast<const torch::optim::AdamOptions&>(param_groups()[0].options());
  if (options.amsgrad() || options.weight_decay() != 0) return torch::optim::Adam::step();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> live, grads;
  for (const torch::Tensor& p : param_groups()[0].params()) {
    if (!p.grad().defined()) continue;  // As Adam: a tensor without a gradient is left alone.
    if (p.grad().is_sparse()) return torch::optim::Adam::step();
    live.push_back(p);
    grads.push_back(p.grad().reshape({-1}));
  }
  if (live.empty()) return {};
  if (!Prepare(live)) return torch::optim::Adam::step();
  const int64_t step = states_[0]->step() + 1;
  for (torch::optim::AdamParamState* s : states_) s->step(step);
  // Adam's update (torch::optim::Adam::step), on the buffers instead of tensor by tensor.
  const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
  const double bias_correction1 = 1 - std::pow(beta1, static_cast<double>(step));
  const double bias_correction2 = 1 - std::pow(beta2, static_cast<double>(step));
  const torch::Tensor grad = torch::cat(grads);
  avg_.mul_(beta1).add_(grad, 1 - beta1);
  avg_sq_.mul_(beta2).addcmul_(grad, grad, 1 - beta2);
  torch::sqrt_out(denom_, avg_sq_);
  denom_.div_(std::sqrt(bias_correction2)).add_(options.eps());
  const double step_size = options.lr() / bias_correction1;
  for (size_t i = 0; i < params_.size(); ++i) params_[i].addcdiv_(avg_views_[i], denom_views_[i], -step_size);
  ++fused_steps_;
  return {};
}

}  // namespace pse::learner
