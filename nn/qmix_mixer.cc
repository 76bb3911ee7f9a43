#include "nn/qmix_mixer.h"

namespace pse::nn {

QMixerImpl::QMixerImpl(int num_agents, int state_dim, int embed, int hypernet_hidden)
    : agents_(num_agents), embed_(embed) {
  using torch::nn::Linear;
  hyper_w1_ = register_module("hyper_w1", torch::nn::Sequential(Linear(state_dim, hypernet_hidden), torch::nn::ReLU(),
                                                                Linear(hypernet_hidden, embed * num_agents)));
  hyper_w2_ = register_module("hyper_w2", torch::nn::Sequential(Linear(state_dim, hypernet_hidden), torch::nn::ReLU(),
                                                                Linear(hypernet_hidden, embed)));
  hyper_b1_ = register_module("hyper_b1", Linear(state_dim, embed));
  value_ = register_module("value", torch::nn::Sequential(Linear(state_dim, embed), torch::nn::ReLU(), Linear(embed, 1)));
}

torch::Tensor QMixerImpl::forward(const torch::Tensor& agent_q, const torch::Tensor& states) {
  const int64_t rows = agent_q.size(0);
  const torch::Tensor w1 = torch::abs(hyper_w1_->forward(states)).view({rows, agents_, embed_});
  const torch::Tensor b1 = hyper_b1_(states).view({rows, 1, embed_});
  const torch::Tensor hidden = torch::elu(torch::bmm(agent_q.view({rows, 1, agents_}), w1) + b1);  // rows × 1 × embed.
  const torch::Tensor w2 = torch::abs(hyper_w2_->forward(states)).view({rows, embed_, 1});
  return (torch::bmm(hidden, w2).view({rows}) + value_->forward(states).view({rows}));
}

}  // namespace pse::nn
