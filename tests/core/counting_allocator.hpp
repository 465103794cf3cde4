// Counting replacements of the global allocation functions (malloc, calloc,
// realloc, free, operator new/delete) for the no-heap tests. Include it in
// exactly ONE translation unit of a test binary: it defines those symbols.
// Not for sanitizer builds, which own these symbols themselves.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

extern "C" {
void* __libc_malloc(std::size_t);               // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t, std::size_t);  // NOLINT(bugprone-reserved-identifier)
void* __libc_realloc(void*, std::size_t);       // NOLINT(bugprone-reserved-identifier)
void __libc_free(void*);                        // NOLINT(bugprone-reserved-identifier)
}

namespace {
// Counting is on between g_counting = true and false; g_allocations counts calls.
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) {
  if (p != nullptr) note();
  __libc_free(p);
}
}

void* operator new(std::size_t n) {
  note();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  if (p != nullptr) note();
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  operator delete(p);
}

namespace {
// Allocations counted while a vector is made and freed: the counter itself must work, or a
// zero count in a no-heap test would prove nothing (expect >= 2).
inline long vector_allocations_counted() {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  delete p;
  g_counting = false;
  return g_allocations.load();
}
}  // namespace
