#include "replay/table_checkpoint.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <utility>

#include "core/error.h"
#include "core/file_io.h"
#include "core/sealed_files.h"

namespace pse::replay {
namespace {

constexpr char kPrefix[] = "table-";
constexpr uint32_t kKeep = 2;
constexpr int kDigestField = proto::ReplayTableCheckpoint::kPayloadSha256FieldNumber;

int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

TableCheckpoints::TableCheckpoints(std::string dir, double every_s, std::string run_id, proto::Task task)
    : dir_(std::move(dir)),
      every_(every_s),
      run_id_(std::move(run_id)),
      task_(task),
      last_save_(std::chrono::steady_clock::now()) {
  if (!(every_s >= 0)) throw Error("replay: services.replay_checkpoint_every must be ≥ 0");
}

TableCheckpoints::Restored TableCheckpoints::Restore(OffPolicyTable* table,
                                                     const std::function<bool(const proto::TrajectoryChunk&)>& accept) {
  proto::ReplayTableCheckpoint saved;
  Restored r;
  r.path = NewestReadableSealedFile(dir_, kPrefix, "replay table", [&](const std::string& path) -> std::string {
    const std::optional<std::string> bytes = ReadWholeFile(path);
    if (!bytes) return "cannot open it";
    return OpenSealedMessage(*bytes, kDigestField, &saved);
  });
  if (r.path.empty()) return r;
  if (saved.run_id() != run_id_ || saved.task() != task_) {
    throw Error("replay: " + r.path + " holds the table of run '" + saved.run_id() + "' (" +
                proto::Task_Name(saved.task()) + "), not of this run '" + run_id_ + "' (" + proto::Task_Name(task_) +
                "); give this run another --checkpoint-dir (pse up: another --out), or --run '" + saved.run_id() +
                "' to resume that one");
  }
  size_t offered = 0;
  r.episodes = table->Restore(saved, [&](const proto::TrajectoryChunk& c) {
    ++offered;
    return accept(c);
  });
  r.refused = offered - r.episodes;
  next_seq_ = saved.seq() + 1;
  // replay/table_log.h reads this line and the save's back.
  spdlog::info("replay: resumed the table from {}: {} episodes ({} refused){}", r.path, r.episodes, r.refused,
               saved.has_created_unix_ms() ? fmt::format(", saved {:.1f} s ago", (UnixMs() - saved.created_unix_ms()) / 1000.0)
                                           : std::string());
  return r;
}

bool TableCheckpoints::MaybeSave(const OffPolicyTable& table) {
  const auto now = std::chrono::steady_clock::now();
  if (every_.count() <= 0 || now - last_save_ < every_) return false;
  last_save_ = now;
  proto::ReplayTableCheckpoint saved;
  saved.set_run_id(run_id_);
  saved.set_task(task_);
  saved.set_created_unix_ms(UnixMs());
  saved.set_seq(next_seq_);
  table.SaveTo(&saved);
  try {
    const std::string bytes = SealMessage(saved, kDigestField);
    // Not flushed to the disk: up to off_policy.buffer_bytes, from the serving
    // loop. A file a power loss cut or emptied is refused by its digest, and
    // the older of the two kept is read instead.
    const std::string path = WriteSealedFile(dir_, kPrefix, next_seq_, bytes, [](const std::string& p, const std::string& b) {
      WriteFileAtomically(p, b, Durability::kPageCache);
    });
    PruneSealedFiles(dir_, kPrefix, kKeep);
    ++next_seq_;
    ++stats_.saves;
    stats_.last_bytes = bytes.size();
    stats_.last_episodes = static_cast<uint64_t>(saved.episodes_size());
    stats_.last_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - now).count();
    spdlog::info("replay: saved the table ({} episodes, {:.1f} MB) as {} in {:.2f} s", saved.episodes_size(),
                 bytes.size() / 1e6, path, stats_.last_seconds);
    return true;
  } catch (const Error& e) {
    if (stats_.failures++ == 0) spdlog::error("replay: cannot save the table: {}; serving on, further failures only counted", e.what());
    return false;
  }
}

}  // namespace pse::replay
