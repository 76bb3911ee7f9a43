// The metrics both replay loops (on-policy FIFO, off-policy table) export,
// registered in one place so that dashboards read the same names for both.
#pragma once

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>

namespace pse::replay {

struct ReplayMetrics {
  explicit ReplayMetrics(prometheus::Registry& registry)
      : dropped(prometheus::BuildCounter().Name("pse_replay_dropped_total").Help("Chunks not stored, by reason.").Register(registry)),
        inserts(prometheus::BuildCounter().Name("pse_replay_inserts_total").Help("Chunks stored.").Register(registry).Add({})),
        served(prometheus::BuildCounter().Name("pse_replay_samples_total").Help("Chunks served to learners.").Register(registry).Add({})),
        batches(prometheus::BuildCounter().Name("pse_replay_batches_total").Help("Batches served.").Register(registry).Add({})),
        size(prometheus::BuildGauge().Name("pse_replay_size").Help("Stored data.").Register(registry)),
        size_chunks(size.Add({{"unit", "chunks"}})),
        size_steps(size.Add({{"unit", "steps"}})),
        size_bytes(size.Add({{"unit", "bytes"}})) {}

  prometheus::Family<prometheus::Counter>& dropped;  // By reason.
  prometheus::Counter& inserts;
  prometheus::Counter& served;
  prometheus::Counter& batches;
  prometheus::Family<prometheus::Gauge>& size;       // By unit.
  prometheus::Gauge& size_chunks;
  prometheus::Gauge& size_steps;
  prometheus::Gauge& size_bytes;   // Serialised size of what is stored.
};

}  // namespace pse::replay
