// pse bench sim and pse bench replay: the simulation and replay-table benchmarks.
#include <cstdio>

#include "bench/replay_bench.h"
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
              "how a formation-change step grows with 8, 16 and 32 robots. Wildlife, a grid\n"
              "world on 5×5 and 7×7 tori, runs 10× the steps: steps with every drone's image\n"
              "drawn against a plain loop over the same grid updates without observations\n"
              "(ratio = updates alone / full; no target: the images are the work). The last\n"
              "line is JSON with `tasks` (steps_per_s, ratio) and `worst_ratio` (Bullet tasks,\n"
              "target >= 0.8).");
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
  std::printf("sim: worst ratio %.3f over the Bullet tasks (target >= 0.8)\n", result.worst_ratio());
  std::printf("%s\n", result.Json().c_str());
  return 0;
}

int BenchReplay(const Args& args) {
  Flags flags("pse bench replay",
              "Inserts real navigation episodes into the off-policy replay table (bounded,\n"
              "rate-limited, thread-safe; half the inserts evict) and samples 32-episode batches\n"
              "from it, against a plain copy of the same episodes into and out of a std::deque,\n"
              "interleaved in the same run. The last line is JSON with episodes/s and MB/s for\n"
              "both and insert_ratio, sample_ratio = table rate / plain rate (target >= 0.5).");
  flags.Bool("json", "end with one JSON line (always printed)")
      .Int("episodes", 2000, "episodes inserted per round")
      .Int("rounds", 3, "interleaved rounds; the best of each counts");
  if (!flags.Parse(args)) return 0;
  if (flags.GetInt("episodes") < 64 || flags.GetInt("rounds") < 1) throw Error("--episodes must be ≥ 64 and --rounds ≥ 1");
  const bench::ReplayBenchResult r =
      bench::RunReplayBench(static_cast<int>(flags.GetInt("episodes")), static_cast<int>(flags.GetInt("rounds")));
  std::printf("replay: insert ratio %.2f, sample ratio %.2f (target >= 0.5)\n%s\n", r.insert_ratio(), r.sample_ratio(),
              r.Json().c_str());
  return 0;
}

}  // namespace pse::tools
