// Cross-built replay (aarch64 / armv7 Linux under qemu-user): the firmware's replay loop
// (firmware/baremetal/replay.hpp) over the embedded 60 s excerpt, output frames as candump
// lines on stdout, for the bit-exact diff against the x86-64 host (tests/cross/CMakeLists.txt).
// Usage: ecu_replay float|double
#include <cstdio>
#include <cstring>

#include "replay.hpp"

extern "C" {
// The budget markers are a bare-metal matter; here they only have to exist.
void sideslip_mark_frame_begin() {}
void sideslip_mark_frame_end() {}
void sideslip_mark_cycle_end() {}
void sideslip_mark_step_begin() {}
void sideslip_mark_step_end() {}
}

namespace {
void write_stdout(const char* s) {
  std::fputs(s, stdout);
}
}  // namespace

int main(int argc, char** argv) {
  const bool use_float = argc == 2 && std::strcmp(argv[1], "float") == 0;
  if (argc != 2 || (!use_float && std::strcmp(argv[1], "double") != 0)) {
    std::fprintf(stderr, "usage: %s float|double\n", argv[0]);
    return 2;
  }
  const sideslip::baremetal::ReplayResult r =
      use_float ? sideslip::baremetal::replay<float>(write_stdout, 0)
                : sideslip::baremetal::replay<double>(write_stdout, 0);
  std::fprintf(stderr, "ecu_replay %s: %u frames, %u output frames\n", argv[1],
               static_cast<unsigned>(r.frames), static_cast<unsigned>(r.outputs));
  if (std::fflush(stdout) != 0) return 1;
  return r.configured && r.outputs > 0 ? 0 : 1;
}
