// What the synchronous trainers (MAPPO's and the off-policy one) share about
// a run's files and progress lines: resuming a CSV, durations for ETAs, the
// run's header, and checkpoint metadata; and pse up's return, windowed as
// theirs is. Not thread-safe.
#pragma once

#include <cstdint>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "proto/checkpoint.pb.h"
#include "proto/config.pb.h"
#include "symmetry/group.h"

namespace pse::train {

// Keeps the CSV's header and the rows whose first column is ≤ `iteration`.
void TruncateCsv(const std::string& csv_path, uint64_t iteration);

// The run's CSV for appending: truncated to `resumed_at` rows when resuming,
// else started afresh with `header`. Throws pse::Error if it cannot be written.
std::ofstream OpenRunCsv(const std::string& csv_path, const char* header, bool resume, uint64_t resumed_at);

// --resume: the newest checkpoint in `checkpoint_dir` (its path in *path),
// with the trainer's part (random stream, counters, window) restored. Throws
// pse::Error if there is none.
proto::Checkpoint ReadResumeCheckpoint(const std::string& checkpoint_dir, std::string* path, std::mt19937_64* rng,
                                       uint64_t* env_steps, uint64_t* episodes, std::deque<double>* window);

// "1h02m", "3m05s", "42s".
std::string FormatDuration(double seconds);

// The run's header lines (printed even when quiet: which D and λ a run used
// belongs in its log). `shape`: e.g. "128 envs × 25 steps per iteration".
void PrintRunHeader(const proto::ExperimentConfig& config, const std::string& shape, const std::string& symmetry,
                    double d, const std::vector<double>& d_per_element,
                    const std::vector<symmetry::GroupElement>& elements, bool per_element);

// A CSV cell: `mean` / `divisor` as the stream prints doubles, or nothing
// before any episode has ended (no mean: a 0 there would read as a return,
// the best one on navigation). Readers skip empty cells (tools/status_csv.h).
std::string ReturnCell(std::optional<double> mean, double divisor = 1);
// For progress lines: "%.2f", or "-- (no episode has ended)".
std::string ReturnText(std::optional<double> mean);
// The window's mean, none while it is empty.
std::optional<double> WindowMean(const std::deque<double>& window);

// Adds a finished episode's return to the window of the last 100.
void PushReturn(double ret, std::deque<double>* window);

// pse up's return, read as pse train's is: the mean over the fleet's newest
// episodes, at least 100 of them (pse train's window) once there are. Fed
// each status row with every actor's running totals (episodes ended, sum of
// their returns) as scraped; `incarnation` changes when the actor restarts,
// and its counts begin again from 0. An actor not observed in a row (a
// failed scrape) adds nothing to it.
class FleetReturnWindow {
 public:
  void Observe(const std::string& actor, int incarnation, double episodes, double return_sum);
  // Ends the row: the mean over the newest rows that cover 100 episodes
  // (all rows before then); none before any episode ended.
  std::optional<double> EndRow();

 private:
  struct Totals {
    double episodes = 0, return_sum = 0;
  };
  struct Seen {
    int incarnation = 0;
    Totals totals;
  };
  std::map<std::string, Seen> last_;  // Per actor, at its last observation.
  Totals row_;                          // This row's new episodes.
  std::deque<Totals> rows_;             // Newest last.
};

// Fills the trainer's part of a checkpoint: config, rng, counters, window, time.
void FillTrainerState(const proto::ExperimentConfig& config, const std::string& rng_text, uint64_t env_steps,
                      uint64_t episodes, const std::deque<double>& window, proto::Checkpoint* checkpoint);

}  // namespace pse::train
