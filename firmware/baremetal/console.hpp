// Console lines and the command line of the bare-metal images (main.cpp, step_cost.cpp) over
// semihosting: the
// platform's, not the application's, so it lives here and not in replay.hpp, which the Linux
// cross test shares.
#pragma once

#include <cstddef>
#include <cstdint>

#include "replay.hpp"  // LineBuffer
#include "semihosting.hpp"

namespace sideslip::baremetal {

// "LABEL<v>\n" on the semihosting stderr. noinline: inlined into app_main it would deepen the
// whole program's measured stack (the budget table's), which this helper has no business doing.
__attribute__((noinline)) inline void write_number(const char* label, std::uint32_t v) {
  LineBuffer b;
  for (const char* p = label; *p != '\0'; ++p) b.put(*p);
  b.decimal(v, 1);
  b.put('\n');
  semihosting::write_stderr(b.c_str());
}

// The number after "key=" (a word of its own) in the semihosting command line (qemu -append
// "..."), or fallback. noinline for the same reason.
__attribute__((noinline)) inline std::size_t command_line_number(const char* key,
                                                                 std::size_t fallback) {
  char cmd[96] = {};
  std::size_t value = fallback;
  if (!semihosting::command_line(cmd, sizeof(cmd))) return value;
  for (std::size_t i = 0; cmd[i] != '\0'; ++i) {
    if (i != 0 && cmd[i - 1] != ' ') continue;
    std::size_t k = 0;
    while (key[k] != '\0' && cmd[i + k] == key[k]) ++k;
    if (key[k] != '\0' || cmd[i + k] != '=') continue;
    value = 0;
    for (k = i + k + 1; cmd[k] >= '0' && cmd[k] <= '9'; ++k) {
      value = value * 10U + static_cast<std::size_t>(cmd[k] - '0');
    }
  }
  return value;
}

}  // namespace sideslip::baremetal
