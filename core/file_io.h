// Whole-file reads and atomic writes: configs, checkpoints, weights files and
// the tests read and write through these. Header-only, so that the config
// library (below pse_core) can use them too.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "core/error.h"

namespace pse {

// The file's bytes, or nullopt if it cannot be opened.
inline std::optional<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// How far WriteFileAtomically takes the bytes before it returns.
enum class Durability {
  kDisk,       // Flushed to the disk, then renamed, then the folder flushed.
  kPageCache,  // Renamed once in the page cache: a power loss may leave the file
               // empty or cut, so only for files whose reader refuses those and
               // has an older copy (the off-policy replay's sealed table, large
               // and written from the serving loop, where a flush would stall it).
};

// Writes `bytes` to path.tmp, then renames it to `path`: a reader sees the old
// file or the whole new one, never half of it — and with kDisk after a power
// loss too (without the flushes a renamed file can come back empty). Throws
// pse::Error naming the file and the cause; a failed write leaves no path.tmp
// behind (on a full disk each would hold on to the space the next try needs).
// `halfway`, if given, runs once half the bytes are in path.tmp (a test hook:
// a learner killed mid-write).
inline void WriteFileAtomically(const std::string& path, std::string_view bytes,
                                Durability durability = Durability::kDisk,
                                const std::function<void()>& halfway = {}) {
  const std::string tmp = path + ".tmp";
  // `err` is the failed call's errno, taken before close() or the message's
  // allocation can change it.
  const auto fail = [&tmp](const std::string& what, int err) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(what + ": " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);  // Less the umask.
  if (fd < 0) throw Error("cannot write " + tmp + ": " + std::strerror(errno));
  const auto write_until = [&](size_t& done, size_t end) {
    while (done < end) {
      const ssize_t n = ::write(fd, bytes.data() + done, end - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : ENOSPC;  // 0 bytes written: the disk took no more.
        ::close(fd);
        fail("cannot write " + tmp, err);
      }
      done += static_cast<size_t>(n);
    }
  };
  size_t done = 0;
  if (halfway) {
    write_until(done, bytes.size() / 2);
    halfway();
  }
  write_until(done, bytes.size());
  if (durability == Durability::kDisk && ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("cannot flush " + tmp + " to the disk", err);
  }
  if (::close(fd) != 0) fail("cannot write " + tmp, errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " to " + path, errno);
  if (durability != Durability::kDisk) return;
  // The rename is durable once the folder is; a folder that cannot be opened
  // (no read permission) leaves it to the file system's own schedule.
  std::string folder = std::filesystem::path(path).parent_path().string();
  if (folder.empty()) folder = ".";
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

}  // namespace pse
