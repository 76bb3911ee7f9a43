#include "learner/flat_adam.h"

#include <cmath>
#include <map>
#include <string>

namespace pse::learner {
namespace {

// Adam's key for a tensor's state (torch/optim/adam.h's state_, keyed as LibTorch's Adam::step keys it).
std::string StateKey(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

}  // namespace

FlatAdam::FlatAdam(const std::vector<torch::Tensor>& params, const torch::optim::AdamOptions& options)
    : torch::optim::Adam(params, options) {}

void FlatAdam::load(torch::serialize::InputArchive& archive) {
  torch::optim::Adam::load(archive);
  state_replaced_ = true;
}

bool FlatAdam::GroupsHold(const std::vector<torch::Tensor>& live) const {
  if (state_replaced_ || live.size() != bound_.size()) return false;
  for (size_t i = 0; i < live.size(); ++i) {
    if (live[i].unsafeGetTensorImpl() != bound_[i].unsafeGetTensorImpl()) return false;
  }
  // A step Adam took (a fallback) may have moved some tensors' counts.
  for (const StepGroup& g : groups_) {
    for (const torch::optim::AdamParamState* s : g.states) {
      if (s->step() != g.states[0]->step()) return false;
    }
  }
  return true;
}

bool FlatAdam::BindBuffers(const std::vector<torch::Tensor>& live) {
  std::map<int64_t, StepGroup> by_step;
  for (const torch::Tensor& p : live) {
    if (!p.is_contiguous() || p.scalar_type() != torch::kFloat32 || !p.is_cpu()) return false;
    auto it = state_.find(StateKey(p));
    int64_t step = 0;
    if (it != state_.end()) {
      const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
      for (const torch::Tensor& moment : {s.exp_avg(), s.exp_avg_sq()}) {
        if (moment.defined() && moment.sizes() != p.sizes()) return false;  // Adam names the mismatch.
      }
      step = s.step();
    }
    by_step[step].params.push_back(p);
  }
  groups_.clear();
  for (auto& [step, group] : by_step) {
    int64_t total = 0;
    for (const torch::Tensor& p : group.params) total += p.numel();
    const auto options = group.params[0].options();
    group.avg = torch::zeros({total}, options);
    group.avg_sq = torch::zeros({total}, options);
    group.denom = torch::empty({total}, options);
    int64_t offset = 0;
    for (const torch::Tensor& p : group.params) {
      auto view = [&](const torch::Tensor& flat) { return flat.narrow(0, offset, p.numel()).view(p.sizes()); };
      const std::string key = StateKey(p);
      auto it = state_.find(key);
      if (it == state_.end()) {
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->step(0);
        it = state_.emplace(key, std::move(fresh)).first;
      }
      auto& state = static_cast<torch::optim::AdamParamState&>(*it->second);
      torch::Tensor avg = view(group.avg), avg_sq = view(group.avg_sq);
      if (state.exp_avg().defined()) avg.copy_(state.exp_avg());
      if (state.exp_avg_sq().defined()) avg_sq.copy_(state.exp_avg_sq());
      state.exp_avg(avg);  // Adam's state is now views into the buffers: what it saves, and steps.
      state.exp_avg_sq(avg_sq);
      group.states.push_back(&state);
      group.avg_views.push_back(avg);
      group.denom_views.push_back(view(group.denom));
      offset += p.numel();
    }
    groups_.push_back(std::move(group));
  }
  bound_ = live;
  state_replaced_ = false;
  return true;
}

torch::Tensor FlatAdam::step(LossClosure closure) {
  if (closure != nullptr || param_groups().size() != 1) return torch::optim::Adam::step(closure);
  const auto& options = static_cast<const torch::optim::AdamOptions&>(param_groups()[0].options());
  if (options.amsgrad() || options.weight_decay() != 0) return torch::optim::Adam::step();
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> live;
  for (const torch::Tensor& p : param_groups()[0].params()) {
    if (!p.grad().defined()) continue;  // As Adam: a tensor without a gradient is left alone.
    if (p.grad().is_sparse()) return torch::optim::Adam::step();
    live.push_back(p);
  }
  if (live.empty()) return {};
  if (!GroupsHold(live) && !BindBuffers(live)) return torch::optim::Adam::step();
  const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
  for (StepGroup& g : groups_) {
    const int64_t step = g.states[0]->step() + 1;
    for (torch::optim::AdamParamState* s : g.states) s->step(step);
    // Adam's update (torch::optim::Adam::step), on the buffers instead of tensor by tensor.
    const double bias_correction1 = 1 - std::pow(beta1, static_cast<double>(step));
    const double bias_correction2 = 1 - std::pow(beta2, static_cast<double>(step));
    std::vector<torch::Tensor> grads;
    for (const torch::Tensor& p : g.params) grads.push_back(p.grad().reshape({-1}));
    const torch::Tensor grad = grads.size() > 1 ? torch::cat(grads) : grads[0];
    g.avg.mul_(beta1).add_(grad, 1 - beta1);
    g.avg_sq.mul_(beta2).addcmul_(grad, grad, 1 - beta2);
    torch::sqrt_out(g.denom, g.avg_sq);
    g.denom.div_(std::sqrt(bias_correction2)).add_(options.eps());
    const double step_size = options.lr() / bias_correction1;
    for (size_t i = 0; i < g.params.size(); ++i) g.params[i].addcdiv_(g.avg_views[i], g.denom_views[i], -step_size);
  }
  ++fused_steps_;
  return {};
}

}  // namespace pse::learner
