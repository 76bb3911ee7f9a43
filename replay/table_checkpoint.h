// The off-policy table's durability: a killed replay resumes with the
// episodes it held (Reverb checkpoints its tables for the same reason), not
// with an empty buffer that QMIX and MADDPG must refill.
//
// Every `every_s` seconds the replay saves its table (OffPolicyTable::SaveTo)
// as dir/table-<seq>.pb, sealed with a SHA-256 and written atomically
// (core/sealed_files.h), and keeps the two newest; a restarted replay takes
// the newest that reads. On disk that is at most twice the table's own bounds
// (off_policy.buffer_episodes, buffer_bytes). A save runs on the replay's
// loop: it copies and serialises the table, so its cost grows with the table
// (logged and exported: pse_replay_table_save_seconds). Not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "proto/common.pb.h"
#include "replay/offpolicy_table.h"

namespace pse::replay {

class TableCheckpoints {
 public:
  // every_s = 0: never saves (Restore still reads what is there).
  TableCheckpoints(std::string dir, double every_s, std::string run_id, proto::Task task);

  struct Restored {
    std::string path;         // "" when nothing was restored.
    size_t episodes = 0;      // Put back into the table.
    size_t refused = 0;       // Saved episodes `accept` refused.
  };
  // Fills a new `table` from the newest readable save, taking the episodes
  // `accept` passes (saves newer than it that do not read are set aside,
  // logged). Throws pse::Error if that save is another run's or task's: its
  // folder belongs to that run (choose another --checkpoint-dir, or the same --run).
  Restored Restore(OffPolicyTable* table, const std::function<bool(const proto::TrajectoryChunk&)>& accept);

  // Saves `table` when every_s has passed since the last save (or since
  // construction); returns whether it saved. A failed write is logged and
  // counted, never thrown: the replay serves on.
  bool MaybeSave(const OffPolicyTable& table);

  struct Stats {
    uint64_t saves = 0, failures = 0;
    double last_seconds = 0;     // Time the last save took.
    uint64_t last_bytes = 0;     // Its file's size.
    uint64_t last_episodes = 0;  // Episodes it holds.
  };
  const Stats& stats() const { return stats_; }
  const std::string& dir() const { return dir_; }

 private:
  const std::string dir_;
  const std::chrono::duration<double> every_;
  const std::string run_id_;
  const proto::Task task_;
  uint64_t next_seq_ = 1;
  std::chrono::steady_clock::time_point last_save_;
  Stats stats_;
};

}  // namespace pse::replay
