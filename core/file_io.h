// Whole-file reads and atomic writes: configs, checkpoints, weights files and
// the tests read and write through these. Header-only, so that the config
// library (below pse_core) can use them too.
#pragma once

#include <filesystem>
#include <fstream>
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

// Writes `bytes` to path.tmp, then renames it to `path`: a reader sees the old
// file or the whole new one, never half of it. Throws pse::Error naming the
// file; a failed write leaves no path.tmp behind (on a full disk each would
// hold on to the space the next try needs).
inline void WriteFileAtomically(const std::string& path, std::string_view bytes) {
  const std::string tmp = path + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) {
      out.close();
      std::filesystem::remove(tmp, ec);
      throw Error("cannot write " + tmp);
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    throw Error("cannot rename " + tmp + " to " + path + ": " + why);
  }
}

}  // namespace pse
