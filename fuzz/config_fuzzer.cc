// Config text → the typed, validated config: any bytes either parse into a
// config that passes validation or throw pse::Error naming the cause.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/config/config.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const pse::proto::ExperimentConfig config = pse::config::ParseConfig(text, "fuzz.pbtxt");
    (void)pse::config::EffectiveConfigText(config);
  } catch (const pse::Error&) {
  }
  return 0;
}
