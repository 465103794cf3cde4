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

namespace {

// Parses "frames=N" out of the semihosting command line.
void parse_args(std::size_t* frames) {
  char cmd[96] = {};
  if (!sh::command_line(cmd, sizeof(cmd))) return;
  for (std::size_t i = 0; cmd[i] != '\0'; ++i) {
    const bool word_start = i == 0 || cmd[i - 1] == ' ';
    if (!word_start) continue;
    if (cmd[i] == 'f' && cmd[i + 1] == 'r' && cmd[i + 2] == 'a' && cmd[i + 3] == 'm' &&
        cmd[i + 4] == 'e' && cmd[i + 5] == 's' && cmd[i + 6] == '=') {
      std::size_t n = 0;
      for (std::size_t k = i + 7; cmd[k] >= '0' && cmd[k] <= '9'; ++k) {
        n = n * 10U + static_cast<std::size_t>(cmd[k] - '0');
      }
      *frames = n;
    }
  }
}

}  // namespace

int sideslip::baremetal::app_main() {
  std::size_t frames = 0;
  parse_args(&frames);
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
