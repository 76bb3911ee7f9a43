// The inference benchmark: the actor network evaluated by the Eigen path that
// actors use against LibTorch (OpenBLAS, inference mode, one thread) on the
// same weights and inputs, at batch sizes 1, 8 and 32.
#pragma once

#include <string>
#include <vector>

namespace pse::bench {

struct InferenceRow {
  int batch = 0;
  double eigen_us = 0;  // Per call.
  double torch_us = 0;
};

struct InferenceResult {
  std::vector<InferenceRow> rows;
  double max_abs_diff = 0;  // Between the two outputs, over every measured batch.
  std::string Json() const;
};

InferenceResult RunInferenceBench(int calls);

}  // namespace pse::bench
