// What startup.cpp offers the application.
#pragma once

#include <cstdint>

namespace sideslip::baremetal {

// Bytes of the stack region ever written (painted at reset, scanned from the bottom).
std::uint32_t stack_high_water_bytes();
std::uint32_t stack_size_bytes();

// The application, called by Reset_Handler; its return value is the semihosting exit status.
// (Not main(): ISO C++ forbids calling main.)
int app_main();

}  // namespace sideslip::baremetal
