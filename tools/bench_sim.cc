// pse bench sim: the simulation benchmark (bench/sim_bench.h).
#include <cstdio>

#include "bench/sim_bench.h"
#include "core/error.h"
#include "core/flags.h"
#include "tools/commands.h"

namespace pse::tools {

int BenchSim(const Args& args) {
  Flags flags("pse bench sim",
              "Steps every task at levels 0 and 8 with a random policy and, in the same run,\n"
              "steps the same Bullet bodies with the same sub-steps and nothing else.\n"
              "ratio = raw Bullet time / full environment time (1 = the environment adds\n"
              "nothing; 0.8 = observations, rewards, noise and fields add 25 %). Then shows\n"
              "how a formation-change step grows with 8, 16 and 32 robots. The last line is\n"
              "JSON with `tasks` (steps_per_s, ratio) and `worst_ratio` (target >= 0.8).");
  flags.Bool("json", "end with one JSON line (always printed; kept for scripts)")
      .Int("steps", 2000, "steps per measurement")
      .Int("rounds", 3, "interleaved rounds; the best of each counts");
  if (!flags.Parse(args)) return 0;
  bench::SimBenchOptions options;
  options.steps = static_cast<int>(flags.GetInt("steps"));
  options.rounds = static_cast<int>(flags.GetInt("rounds"));
  if (options.steps < 10 || options.rounds < 1) throw Error("--steps must be ≥ 10 and --rounds ≥ 1");
  std::printf("sim bench: %d steps per measurement, best of %d rounds\n", options.steps, options.rounds);
  const bench::SimBenchResult result = bench::RunSimBench(options);
  std::printf("sim: worst ratio %.3f (target >= 0.8)\n", result.worst_ratio());
  std::printf("%s\n", result.Json().c_str());
  return 0;
}

}  // namespace pse::tools
