// Negative control of the link-time heap trap (CMakeLists.txt): this program allocates, so
// linking it with --wrap=malloc and no __wrap_malloc must fail. Never built by default.
#include <cstdlib>

#include "startup.hpp"

int sideslip::baremetal::app_main() {
  void* volatile p = std::malloc(16);
  return p == nullptr ? 1 : 0;
}
