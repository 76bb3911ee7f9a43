// QMIX's monotonic mixing network (Rashid et al. 2018): Q_tot from the agents'
// chosen Q-values, with weights made by hypernetworks from the global state.
// Absolute values keep every weight ≥ 0, so ∂Q_tot/∂Q_i ≥ 0; ELU between the
// two mixing layers; the final bias is a state-value V(s). Includes LibTorch.
//
//   Q_tot = w2(s)ᵀ · ELU(W1(s)ᵀ q + b1(s)) + V(s),  W1 = |hyper_w1(s)|, w2 = |hyper_w2(s)|
#pragma once

#include <torch/torch.h>

namespace pse::nn {

class QMixerImpl : public torch::nn::Module {
 public:
  // hypernet_hidden: width of the two-layer hypernetworks (pymarl's hypernet_embed).
  QMixerImpl(int num_agents, int state_dim, int embed, int hypernet_hidden);
  // agent_q: rows × num_agents; states: rows × state_dim → rows.
  torch::Tensor forward(const torch::Tensor& agent_q, const torch::Tensor& states);

 private:
  int agents_, embed_;
  torch::nn::Sequential hyper_w1_{nullptr}, hyper_w2_{nullptr}, value_{nullptr};
  torch::nn::Linear hyper_b1_{nullptr};
};
TORCH_MODULE(QMixer);

}  // namespace pse::nn
