#include "learner/offpolicy/offpolicy_learner.h"

#include "core/error.h"
#include "learner/offpolicy/maddpg.h"
#include "learner/offpolicy/qmix.h"
#include "nn/model_spec.h"

namespace pse::learner {

proto::ModelSpec OffPolicyModelSpec(const proto::ExperimentConfig& config, const sim::TaskSpec& spec) {
  const bool discrete = spec.action.num_actions > 0;
  std::vector<int> hidden(config.off_policy().hidden_sizes().begin(), config.off_policy().hidden_sizes().end());
  if (hidden.empty()) hidden = {64, 64};
  proto::ModelSpec m = nn::MlpSpec(spec.obs_dim, spec.state_dim, discrete ? spec.action.num_actions : spec.action.dim,
                                   discrete, hidden, /*feature_norm=*/false, "relu");
  m.set_num_agents(static_cast<uint32_t>(spec.num_agents));
  m.set_obs_slots(spec.obs_layout.Signature());
  return m;
}

std::unique_ptr<OffPolicyLearner> MakeOffPolicyLearner(const proto::ExperimentConfig& config, const sim::TaskSpec& spec) {
  switch (config.algorithm()) {
    case proto::QMIX: return MakeQmixLearner(config, spec);
    case proto::MADDPG: return MakeMaddpgLearner(config, spec);
    default: throw Error("learner: " + proto::Algorithm_Name(config.algorithm()) + " is not an off-policy algorithm");
  }
}

}  // namespace pse::learner
