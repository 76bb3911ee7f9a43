// pse-actor: one actor process (actor/actor_service.h). Start as many as you like.
#include <cstdio>

#include "actor/actor_service.h"

int main(int argc, char** argv) {
  try {
    pse::Flags flags("pse-actor --config FILE [--id ID] [--index I]",
                     "Steps environments with the newest policy weights and streams trajectory chunks.");
    flags.String("id", "", "actor id (default: hostname-pid)").Int("index", 0, "actor index: offsets the metrics port and the seed (-1: a container replica, seeded from its id)");
    pse::ServiceContext ctx("actor", std::vector<std::string>(argv + 1, argv + argc), flags);
    if (ctx.help_shown()) return 0;
    pse::actor::RunActorService(ctx, ctx.flags().GetString("id"), static_cast<int>(ctx.flags().GetInt("index")));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pse-actor: %s\n", e.what());
    return 1;
  }
}
