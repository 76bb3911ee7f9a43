// SHA-256 of a byte string, as lowercase hex: the checksum `pse pull-weights`
// prints for a weights file, so that `sha256sum FILE` on a robot confirms it
// holds the same snapshot (FIPS 180-4; no crypto library needed for this).
#pragma once

#include <string>
#include <string_view>

namespace pse {

std::string Sha256Hex(std::string_view bytes);

}  // namespace pse
