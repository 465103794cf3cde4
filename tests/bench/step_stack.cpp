// See step_stack.hpp. The wrappers are noinline so that each is a node of the
// call graph GCC writes (.ci) with the frames of everything it inlined.
#include "step_stack.hpp"

#include <pthread.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace sideslip::bench {

__attribute__((noinline)) core::SmootherOutput<double> stack_step_fixed_lag_double(
    core::FixedLagSmoother<double, 5>* s, const core::Sample<double>& in) {
  return s->step(in);
}

__attribute__((noinline)) core::SmootherOutput<float> stack_step_fixed_lag_float(
    core::FixedLagSmoother<float, 5>* s, const core::Sample<float>& in) {
  return s->step(in);
}

__attribute__((noinline)) core::KalmanOutput<double> stack_step_kalman_double(
    core::LinearKalmanFilter<double>* k, const core::Sample<double>& in) {
  return k->step(in);
}

namespace {
constexpr unsigned char kPaint = 0xA5U;

struct ThreadJob {
  void (*fn)(void*);
  void* arg;
};

void* run_job(void* p) {
  const ThreadJob* job = static_cast<const ThreadJob*>(p);
  job->fn(job->arg);
  return nullptr;
}
}  // namespace

std::size_t painted_stack_bytes(void (*fn)(void*), void* arg, std::size_t stack_bytes) {
  // Page-aligned storage for the thread's stack, painted before the thread starts.
  constexpr std::size_t kAlign = 4096;
  constexpr std::size_t kMaxStack = std::size_t{1} << 24U;
  if (stack_bytes < kAlign || stack_bytes > kMaxStack) return 0;
  std::vector<unsigned char> storage(stack_bytes + kAlign);
  const auto base_addr = reinterpret_cast<std::uintptr_t>(storage.data());
  unsigned char* stack = storage.data() + ((kAlign - base_addr % kAlign) % kAlign);
  std::memset(stack, kPaint, stack_bytes);
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return 0;
  if (pthread_attr_setstack(&attr, stack, stack_bytes) != 0) {
    pthread_attr_destroy(&attr);
    return 0;
  }
  ThreadJob job{fn, arg};
  pthread_t thread;
  if (pthread_create(&thread, &attr, run_job, &job) != 0) {
    pthread_attr_destroy(&attr);
    return 0;
  }
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  // The stack grows down: the lowest byte no longer holding the paint marks the high-water mark.
  std::size_t first_used = 0;
  while (first_used < stack_bytes && stack[first_used] == kPaint) ++first_used;
  return stack_bytes - first_used;
}

}  // namespace sideslip::bench
