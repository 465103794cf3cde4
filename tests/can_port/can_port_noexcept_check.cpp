// Compiles the CanPort headers with -fno-exceptions -fno-rtti, as on the ECU,
// and instantiates a generic firmware-style step against the in-memory port.
#include "sideslip/hal/can_port.hpp"
#include "sideslip/hal/memory_can_port.hpp"

namespace {

// How firmware uses a port: a template on the backend, so no virtual call.
template <class Port>
sideslip::hal::CanStatus echo_once(sideslip::hal::CanPort<Port>& port) {
  sideslip::hal::TimedCanFrame frames[4];
  const auto r = port.receive(frames, 0);
  for (std::size_t i = 0; i < r.count; ++i) {
    const auto s = port.transmit(frames[i].frame);
    if (s != sideslip::hal::CanStatus::kOk) return s;
  }
  return r.status;
}

}  // namespace

sideslip::hal::CanStatus sideslip_can_port_noexcept_check() {
  sideslip::hal::MemoryCanPort<4, 4> port;
  return echo_once(port);
}
