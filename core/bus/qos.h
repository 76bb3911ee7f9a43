// The two QoS profiles of pse topics (DESIGN.md §2).
//
//   kStream  trajectories, sample requests, batches: RELIABLE, KEEP_ALL, bounded
//            by resource limits, so a slow reader blocks the writer (up to
//            max_blocking) instead of losing data.
//   kLatest  weights, symmetry estimates: RELIABLE, KEEP_LAST 1,
//            TRANSIENT_LOCAL, so a late joiner gets the newest sample at once.
#pragma once

namespace pse::bus {

enum class QosProfile { kStream, kLatest };

}  // namespace pse::bus
