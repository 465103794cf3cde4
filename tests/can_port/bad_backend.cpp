// Compile-fail fixture (tests/can_port/CMakeLists.txt, can_port.rejects_*): a backend with one
// defect, selected by SIDESLIP_BAD_BACKEND, used through the CanPort base. Each variant must fail
// to build with the is_can_port static_assert; the control variant (0) must build, which proves
// that the failures come from the defect and not from the fixture.
#include <cstddef>
#include <cstdint>

#include "sideslip/hal/can_port.hpp"

namespace hal = sideslip::hal;

class Backend : public hal::CanPort<Backend> {
 public:
#if SIDESLIP_BAD_BACKEND != 1  // 1: no receive_impl
  hal::CanReceiveResult receive_impl(hal::TimedCanFrame* /*frames*/, std::size_t /*capacity*/,
                                     std::int32_t /*timeout_ms*/) {
    return {};
  }
#endif
#if SIDESLIP_BAD_BACKEND == 2  // 2: transmit_impl returns bool instead of CanStatus
  bool transmit_impl(const hal::CanFrame& /*frame*/) {
    return true;
  }
#else
  hal::CanStatus transmit_impl(const hal::CanFrame& /*frame*/) {
    return hal::CanStatus::kOk;
  }
#endif
#if SIDESLIP_BAD_BACKEND == 3  // 3: bus_status_impl not const
  hal::CanBusStatus bus_status_impl() {
    return {};
  }
#else
  hal::CanBusStatus bus_status_impl() const {
    return {};
  }
#endif
};

int use_backend() {
  Backend port;
  hal::CanPort<Backend>& base = port;
  // A non-const call only, so that variant 3 reaches the assertion through receive/transmit and
  // not through a missing const overload.
  return static_cast<int>(base.transmit(hal::CanFrame{}));
}
