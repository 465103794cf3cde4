// The blend as the ECU's estimator (sideslip-ecu-blend.elf: main.cpp built with
// SIDESLIP_ECU_BLEND): its estimator type and options, shared with the step-cost image's blend
// (other_estimators.hpp) and the host test that holds both to the same bits
// (tests/firmware/test_other_estimators.cpp). Not the ECU's default: a measured candidate
// (docs/cross-builds.md, "The blend as the ECU's estimator").
#pragma once

#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/firmware/ecu_estimator.hpp"

namespace sideslip::baremetal {

// Gauss-Newton iterations of the blend's saturating smoother in the blend image: 1, chosen on the
// zoo's training drives (scripts/blend-weight-stats with GN_ITERATIONS=1 and 3; docs/estimators.md,
// "The blend on the ECU"): the step at 3 iterations does not fit the M4F's 12,000-instruction
// cycle. `iterations=N` on the image's command line overrides it (the bit-exact test runs 3).
constexpr int kEcuBlendIterations = 1;

// Both components' monitor rings hold the default NIS window (100 cells), not the 400 a host
// config may set: their RAM is most of the blend's.
template <typename Scalar>
using EcuBlendEstimator = firmware::BlendEcuEstimator<Scalar, 5, 8, core::kLinearMonitorCapacity>;

// Every component at its defaults (the saturating smoother's friction 1.0, window 5) but for the
// Gauss-Newton iterations (the step-cost image's and the host test's); the images add their
// vehicle file's [kalman] and [monitor] band (replay_blend_options, replay.hpp).
template <typename Scalar>
firmware::BlendEcuOptions<Scalar> blend_options(int gauss_newton_iterations) {
  firmware::BlendEcuOptions<Scalar> o;
  o.saturating.gauss_newton_iterations = gauss_newton_iterations;
  return o;
}

}  // namespace sideslip::baremetal
