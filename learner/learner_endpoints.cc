#include "learner/learner_endpoints.h"

#include "core/error.h"

namespace pse::learner {

std::optional<BatchSource::Episodes> BatchSource::SampleEpisodes(uint32_t, uint64_t, std::chrono::milliseconds) {
  throw Error("learner: this batch source serves no whole episodes");
}

}  // namespace pse::learner
