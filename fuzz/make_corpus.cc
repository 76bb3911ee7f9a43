// Writes the fuzzers' seed corpus from real messages (make fuzz-corpus):
// chunks an actor would send, a loadable snapshot, saved simulator states,
// for navigation and formation change. Config seeds are configs/*.pbtxt.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "nn/eigen_policy.h"
#include "rollout/chunks.h"
#include "rollout/rollout.h"
#include "sim/make_env.h"
#include "tests/util/messages.h"

namespace {

void Write(const std::string& path, const google::protobuf::MessageLite& message) {
  std::ofstream out(path, std::ios::binary);
  out << message.SerializeAsString();
  if (!out) {
    std::fprintf(stderr, "make_corpus: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_corpus OUT (writes OUT/{weights,chunk,sim_state}/*)\n");
    return 2;
  }
  const std::string out = argv[1];
  std::mt19937_64 rng(1);
  for (const pse::proto::Task task : {pse::proto::NAVIGATION, pse::proto::FORMATION_CHANGE}) {
    const std::string name = pse::sim::TaskName(task);
    pse::rollout::RolloutCollector collector(task, pse::sim::EnvOptions{}, 2, 7);
    const pse::sim::TaskSpec& spec = collector.spec();
    const bool discrete = spec.action.num_actions > 0;
    const pse::proto::WeightsSnapshot weights = pse::testing::ConstantPolicyWeights(
        3, spec.obs_dim, discrete ? spec.action.num_actions : spec.action.dim, discrete, 0.1f);
    Write(out + "/weights/" + name, weights);
    pse::rollout::EpisodeStats stats;
    const pse::rollout::RolloutBatch batch =
        collector.Collect(pse::nn::EigenPolicy::FromSnapshot(weights), 5, rng, &stats);
    pse::rollout::ChunkOrigin origin;
    origin.run_id = "fuzz";
    origin.actor_id = "actor-0";
    origin.policy_version = 3;
    origin.task = task;
    Write(out + "/chunk/" + name, pse::rollout::ChunksFromBatch(batch, origin).front());
    std::unique_ptr<pse::sim::Env> env = pse::sim::MakeEnv(task, pse::sim::EnvOptions{});
    Write(out + "/sim_state/" + name + "_start", env->Save());
    for (int t = 0; t < 3; ++t) env->Step(Eigen::MatrixXf::Zero(spec.num_agents, std::max(1, spec.action.dim)));
    Write(out + "/sim_state/" + name + "_step3", env->Save());
  }
  return 0;
}
