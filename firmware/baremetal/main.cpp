// Bare-metal ECU image for qemu's MPS2 boards: the portable EcuApplication (firmware/) with its
// CAN input served by the log embedded in flash (replay_frames.hpp), output frames as candump
// lines on the semihosting stdout, a summary on its stderr, exit status through semihosting.
//
// Command line (qemu -append "..."), for the budget run of scripts/firmware-budget:
//   frames=N   replay only the first N frames
// Exit status: 0 ok; 1 configuration rejected; 2 no output; 4 stack region exhausted;
// 3 a fault (startup.cpp).
#include <cstddef>
#include <cstdint>

#include "console.hpp"
#include "marker_definitions.hpp"
#include "replay.hpp"
#include "semihosting.hpp"
#include "startup.hpp"

#ifndef SIDESLIP_FIRMWARE_SCALAR
#error "SIDESLIP_FIRMWARE_SCALAR (float or double) must be defined by the build"
#endif

namespace sh = sideslip::baremetal::semihosting;

int sideslip::baremetal::app_main() {
  const std::size_t frames = sideslip::baremetal::command_line_number("frames", 0);
  const sideslip::baremetal::ReplayResult r = sideslip::baremetal::replay<SIDESLIP_FIRMWARE_SCALAR>(
      [](const char* line) { sh::write_stdout(line); }, frames);
  const std::uint32_t stack = sideslip::baremetal::stack_high_water_bytes();
  sideslip::baremetal::write_number("firmware: frames ", r.frames);
  sideslip::baremetal::write_number("firmware: output frames ", r.outputs);
  sideslip::baremetal::write_number("firmware: stack high-water bytes ", stack);
  if (!r.configured) return 1;
  if (r.outputs == 0U && sideslip::baremetal::kReplayFrameCount > 0U) return 2;
  if (stack + 64U >= sideslip::baremetal::stack_size_bytes()) return 4;
  return 0;
}
