// The one error type of pse: setup and input failures that end an operation.
//
// Convention (STYLE.md §3): code that cannot go on throws pse::Error with a
// message naming the cause (file, line, field, topic). Adapters around throwing
// libraries (DDS, protobuf, LibTorch) convert their failures to pse::Error;
// `main()` holds the last catch, logs and exits non-zero. Per-message problems on
// a hot path (a corrupt sample on a topic) are not exceptions: they are dropped,
// counted and logged once per cause. Asserts are for bugs only.
#pragma once

#include <stdexcept>
#include <string>

namespace pse {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace pse
