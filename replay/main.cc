// pse-replay: the replay service (replay/replay_service.h).
#include <spdlog/spdlog.h>

#include <cstdio>

#include "core/error.h"
#include "replay/replay_service.h"

int main(int argc, char** argv) {
  try {
    pse::ServiceContext ctx("replay", std::vector<std::string>(argv + 1, argv + argc),
                            pse::Flags("pse-replay --config FILE",
                                       "Stores trajectory chunks from actors and serves batches to learners."));
    if (ctx.help_shown()) return 0;
    pse::replay::RunReplayService(ctx);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-replay: %s\n", e.what());
    return 1;
  }
}
