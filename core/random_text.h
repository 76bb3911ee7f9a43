// A random stream's exact state as text (the standard's operator<< form), for
// saved states and checkpoints: a restored stream continues bit-identically.
#pragma once

#include <random>
#include <sstream>
#include <string>

#include "core/error.h"

namespace pse {

inline std::string RandomStateText(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

// Throws pse::Error naming `what` (the file or state it came from) if the
// text is not a stream state; *rng is unchanged then.
inline void RestoreRandomState(const std::string& text, const std::string& what, std::mt19937_64* rng) {
  std::istringstream in(text);
  std::mt19937_64 restored;
  in >> restored;
  if (in.fail()) throw Error(what + " has a corrupt random stream");
  *rng = restored;
}

}  // namespace pse
