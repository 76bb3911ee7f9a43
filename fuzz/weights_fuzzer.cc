// Bytes off pse_weights → WeightsSnapshot → the actors' Eigen policy: a
// snapshot either loads into a policy that acts (finite or not, never out of
// bounds) or throws pse::Error.
#include <cstddef>
#include <cstdint>
#include <random>

#include "core/error.h"
#include "nn/eigen_policy.h"
#include "proto/weights.pb.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pse::proto::WeightsSnapshot snapshot;
  if (!snapshot.ParseFromArray(data, static_cast<int>(size))) return 0;  // The bus counts these as parse errors.
  try {
    const pse::nn::EigenPolicy policy = pse::nn::EigenPolicy::FromSnapshot(snapshot);
    const int obs_dim = static_cast<int>(policy.spec().obs_dim());
    if (obs_dim <= 0 || obs_dim > 4096) return 0;
    std::mt19937_64 rng(1);
    (void)policy.Act(Eigen::MatrixXf::Zero(2, obs_dim), rng);
  } catch (const pse::Error&) {
  }
  return 0;
}
