// Replaces the global operator new/delete to count allocations. In its own translation unit
// so the compiler cannot inline malloc/free into callers (GCC's -Wmismatched-new-delete).
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

long allocation_count() {
  return g_allocations.load();
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
