// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, read
// back, closed): for a supervisor or a test that must hand a port to a child
// before the child binds it. 0 if no socket could be bound.
#pragma once

#include <cstdint>

namespace pse {

uint16_t FreeLoopbackPort();

}  // namespace pse
