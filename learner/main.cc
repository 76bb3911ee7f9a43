// pse-learner: the learner service (learner/learner_service.h).
#include <cstdint>
#include <cstdio>

#include "learner/learner_service.h"

int main(int argc, char** argv) {
  try {
    pse::Flags flags("pse-learner --config FILE [--checkpoint-dir DIR]",
                     "Trains on batches from the replay service and publishes versioned weights.");
    flags.String("checkpoint-dir", "", "checkpoint folder (default: services.checkpoint_dir/RUN)")
        .Int("rank", -1, "data-parallel rank, 0 … services.learners − 1 (default: $PSE_LEARNER_RANK, else the host name's ordinal, else 0)")
        .Int("learners", 0, "data-parallel learner count (default: services.learners)")
        .String("rendezvous-host", "", "rank 0's address (default: services.learner_rendezvous_host)")
        .Int("rendezvous-port", 0, "learner group's TCPStore port (default: services.learner_rendezvous_port)")
        .Int("steps", -1, "env steps to train on, then stop training and keep serving the weights (default: "
                          "total_env_steps; 0: train until stopped)");
    pse::ServiceContext ctx("learner", std::vector<std::string>(argv + 1, argv + argc), flags);
    if (ctx.help_shown()) return 0;
    std::string dir = ctx.flags().GetString("checkpoint-dir");
    if (dir.empty()) dir = ctx.config().services().checkpoint_dir() + "/" + ctx.config().run_id();
    const auto& f = ctx.flags();
    const uint64_t budget = f.GetInt("steps") >= 0 ? static_cast<uint64_t>(f.GetInt("steps")) : ctx.config().total_env_steps();
    pse::learner::RunLearnerService(
        ctx, dir,
        pse::learner::PlaceFromFlags(ctx.config(), f.GetInt("rank"), f.GetInt("learners"), f.GetString("rendezvous-host"),
                                     f.GetInt("rendezvous-port")),
        budget);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-learner: %s\n", e.what());
    return 1;
  }
}
