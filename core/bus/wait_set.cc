#include "core/bus/wait_set.h"

#include <dds/dds.h>

#include <algorithm>
#include <string>

#include "core/error.h"

namespace pse::bus {

WaitSet::WaitSet(Participant& participant) : waitset_(dds_create_waitset(participant.dds_participant())) {
  if (waitset_ < 0) throw Error(std::string("bus: cannot create a wait set: ") + dds_strretcode(waitset_));
}

WaitSet::~WaitSet() { dds_delete(waitset_); }

void WaitSet::Add(RawSubscriber& subscriber) {
  // A read condition may serve several wait sets: the subscriber keeps its own for Take(timeout).
  const dds_return_t rc = dds_waitset_attach(waitset_, subscriber.read_condition_, subscriber.read_condition_);
  if (rc != DDS_RETCODE_OK) {
    throw Error("bus: cannot wait on topic '" + subscriber.topic() + "' in a wait set: " + dds_strretcode(rc));
  }
}

bool WaitSet::Wait(std::chrono::milliseconds timeout) {
  const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(std::max<int64_t>(0, timeout.count())));
  if (n < 0) throw Error(std::string("bus: waiting on a wait set failed: ") + dds_strretcode(n));
  return n > 0;
}

}  // namespace pse::bus
