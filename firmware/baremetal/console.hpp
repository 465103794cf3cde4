// Console lines of the bare-metal images (main.cpp, step_cost.cpp) over semihosting: the
// platform's, not the application's, so it lives here and not in replay.hpp, which the Linux
// cross test shares.
#pragma once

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

}  // namespace sideslip::baremetal
