// pse-replay: the replay service (replay/replay_service.h).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <string>

#include "core/error.h"
#include "replay/replay_service.h"

int main(int argc, char** argv) {
  try {
    pse::Flags flags("pse-replay --config FILE [--checkpoint-dir DIR]",
                     "Stores trajectory chunks from actors and serves batches to learners.");
    flags.String("checkpoint-dir", "",
                 "off-policy: where the table is saved and resumed from (default: services.checkpoint_dir/RUN/replay)");
    pse::ServiceContext ctx("replay", std::vector<std::string>(argv + 1, argv + argc), flags);
    if (ctx.help_shown()) return 0;
    std::string dir = ctx.flags().GetString("checkpoint-dir");
    if (dir.empty()) dir = ctx.config().services().checkpoint_dir() + "/" + ctx.config().run_id() + "/replay";
    pse::replay::RunReplayService(ctx, dir);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-replay: %s\n", e.what());
    return 1;
  }
}
