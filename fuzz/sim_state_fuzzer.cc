// A saved simulator state (checkpoints, pse render, the quantifier's pairs)
// → Env::Restore: bytes either restore into an environment that steps, or
// throw pse::Error.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "core/error.h"
#include "proto/sim_state.pb.h"
#include "sim/make_env.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pse::proto::SimStateData state;
  if (!state.ParseFromArray(data, static_cast<int>(size))) return 0;
  static std::unique_ptr<pse::sim::Env> env = pse::sim::MakeEnv(pse::proto::NAVIGATION, pse::sim::EnvOptions{});
  try {
    env->Restore(state);
    (void)env->Step(Eigen::MatrixXf::Zero(env->spec().num_agents, env->spec().action.dim > 0 ? env->spec().action.dim : 1));
  } catch (const pse::Error&) {
  }
  return 0;
}
