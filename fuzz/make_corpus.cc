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
#include "proto/symmetry.pb.h"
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
    std::fprintf(stderr, "usage: make_corpus OUT (writes OUT/{weights,chunk,sim_state,symmetry}/*)\n");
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
  // What the quantifier publishes: partial symmetry with per-element λ.
  pse::proto::SymmetryEstimate estimate;
  estimate.set_run_id("fuzz");
  estimate.set_d_mean(0.93);
  estimate.set_d_std(0.02);
  estimate.set_sample_count(512);
  estimate.set_lambda_augment(0.81);
  estimate.set_lambda_loss(0.88);
  estimate.set_learner_iteration(40);
  estimate.set_regime(pse::proto::C1_PARTIAL);
  estimate.set_epsilon(0.01);
  estimate.set_delta(0.04);
  estimate.set_bound(3.2);
  estimate.set_horizon(25);
  estimate.set_definition("state_change/shared");
  for (uint32_t q = 1; q < 4; ++q) {
    pse::proto::GroupElementEstimate* g = estimate.add_per_element();
    g->set_quarter_turns(q);
    g->set_d_mean(0.9 + 0.02 * q);
    g->set_lambda_augment(0.8);
    g->set_lambda_loss(0.85);
  }
  Write(out + "/symmetry/partial", estimate);
  estimate.clear_per_element();
  estimate.set_regime(pse::proto::C2_NONE);
  estimate.set_lambda_augment(0);
  estimate.set_lambda_loss(0);
  Write(out + "/symmetry/none", estimate);
  return 0;
}
