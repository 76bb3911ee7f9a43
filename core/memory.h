// Process-wide allocator tuning for services that stream large messages.
//
// glibc returns freed memory at the top of the heap to the kernel (trim) and
// serves blocks above a threshold with mmap; a process that parses and frees
// 100 KB–4 MB messages thousands of times a second then spends most of its time
// in sbrk/munmap syscalls and page faults (measured: bus throughput ×3 with
// this tuning, DDS included). Call once at the start of main(). In the
// processes linked with tcmalloc (pse_use_tcmalloc: the learner, pse-torch)
// the calls reach its mallopt, which ignores them: it keeps freed spans itself.
#pragma once

namespace pse {

void TuneAllocatorForLargeMessages();

}  // namespace pse
