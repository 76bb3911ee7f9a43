// Builds the ModelSpec of an MLP actor-critic: one place for what a spec holds.
#pragma once

#include <string>
#include <vector>

#include "proto/weights.pb.h"

namespace pse::nn {

// `action_dim`: number of actions (discrete) or values per action (Gaussian).
// `activation`: "relu" or "tanh".
inline proto::ModelSpec MlpSpec(int obs_dim, int state_dim, int action_dim, bool discrete, const std::vector<int>& hidden,
                                bool feature_norm, const std::string& activation = "relu") {
  proto::ModelSpec m;
  m.set_obs_dim(static_cast<uint32_t>(obs_dim));
  m.set_state_dim(static_cast<uint32_t>(state_dim));
  m.set_action_dim(static_cast<uint32_t>(action_dim));
  m.set_discrete_actions(discrete);
  for (int h : hidden) m.add_hidden_sizes(static_cast<uint32_t>(h));
  m.set_activation(activation);
  m.set_feature_norm(feature_norm);
  return m;
}

}  // namespace pse::nn
