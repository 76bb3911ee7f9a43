#include "core/memory.h"

#include <malloc.h>

namespace pse {

void TuneAllocatorForLargeMessages() {
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // Keep up to 256 MiB of freed heap for reuse.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);   // Only blocks above 32 MiB get their own mapping.
}

}  // namespace pse
