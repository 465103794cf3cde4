// Out-of-line step functions, compiled in their own TU (step_stack.cpp) with
// -fstack-usage -fcallgraph-info=su, so that the worst stack depth of one step
// can be read from GCC's own figures, and a stack-painting measurement of the
// same functions on a thread with a known, painted stack.
#pragma once

#include <cstddef>

#include "sideslip/core/sideslip.hpp"

namespace sideslip::bench {

core::SmootherOutput<double> stack_step_fixed_lag_double(core::FixedLagSmoother<double, 5>* s,
                                                         const core::Sample<double>& in);
core::SmootherOutput<float> stack_step_fixed_lag_float(core::FixedLagSmoother<float, 5>* s,
                                                       const core::Sample<float>& in);
core::KalmanOutput<double> stack_step_kalman_double(core::LinearKalmanFilter<double>* k,
                                                    const core::Sample<double>& in);

// Runs fn(arg) on a thread whose stack (stack_bytes) is painted with a pattern
// first; returns the number of bytes below the stack top that were written.
// The same measurement of an empty function gives the thread's own overhead.
std::size_t painted_stack_bytes(void (*fn)(void*), void* arg, std::size_t stack_bytes);

}  // namespace sideslip::bench
