// Step cost of every core estimator on the bare-metal target (scripts/step-cost): the ECU
// application replays the embedded excerpt as sideslip-ecu.elf does, and each sample it steps
// its fixed-lag smoother on is also stepped through the Kalman filter, the saturating smoother
// and the blend (docs/estimators.md), each between its own pair of markers. It measures what a
// default other than fgls would cost on the ECU; it is not an ECU image (nothing is sent).
//
// Command line (qemu -append "..."): frames=N replays only the first N frames; iterations=N
// gives the saturating smoother (alone and in the blend) N Gauss-Newton iterations per step
// (1..8, default 3 as `sideslip estimate`).
// Exit status: 0 ok; 1 a configuration rejected; 2 no estimator step; 3 a fault (startup.cpp).
#include <cstddef>
#include <cstdint>

#include "console.hpp"
#include "marker_definitions.hpp"
#include "replay.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "startup.hpp"

#ifndef SIDESLIP_FIRMWARE_SCALAR
#error "SIDESLIP_FIRMWARE_SCALAR (float or double) must be defined by the build"
#endif

namespace core = sideslip::core;

// The estimator markers of this image (marker_definitions.hpp has the frame, cycle and step
// markers); distinct bodies keep them distinct functions.
extern "C" {
__attribute__((noinline, used)) void sideslip_mark_kalman_begin() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_kalman_end() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_saturating_begin() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_saturating_end() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_blend_begin() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop");
}
__attribute__((noinline, used)) void sideslip_mark_blend_end() {
  __asm__ volatile("nop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop\n\tnop");
}
}

namespace {

using Scalar = SIDESLIP_FIRMWARE_SCALAR;
constexpr std::size_t kWindow = 5;  // the ECU's window, the saturating smoother's too

// Static: the estimators are the ECU's kind of objects, not stack frames.
core::LinearKalmanFilter<Scalar> g_kalman;
core::SaturatingFixedLagSmoother<Scalar, kWindow> g_saturating;
core::KalmanSaturatingBlend<Scalar, kWindow> g_blend;

// Keeps each estimate observable, so the compiler cannot drop a step.
volatile Scalar g_sink = Scalar(0);

}  // namespace

int sideslip::baremetal::app_main() {
  const firmware::EcuConfig<Scalar> cfg = replay_config<Scalar>();
  // Each estimator's defaults (the saturating one with friction 1.0), on the ECU's vehicle.
  const core::KalmanConfig<Scalar> kalman{};
  core::SaturatingConfig<Scalar> saturating{};
  saturating.gauss_newton_iterations = static_cast<int>(command_line_number("iterations", 3));
  const core::BlendConfig<Scalar> blend{};
  if (g_kalman.configure(cfg.estimator, kalman) != core::kStatusOk ||
      g_saturating.configure(cfg.estimator, saturating, kWindow) != core::kStatusOk ||
      g_blend.configure(cfg.estimator, kalman, saturating, blend) != core::kStatusOk) {
    return 1;
  }
  std::uint32_t steps = 0;
  // After each output of the ECU's replay: the sample its smoother was just stepped on (stale
  // signals NaN, as it saw them) through the other estimators.
  auto others = [&](const firmware::EcuStep<Scalar>& step) {
    const core::Sample<Scalar>& s = step.input.sample;
    sideslip_mark_kalman_begin();
    const core::KalmanOutput<Scalar> k = g_kalman.step(s);
    sideslip_mark_kalman_end();
    sideslip_mark_saturating_begin();
    const auto sat = g_saturating.step(s);
    sideslip_mark_saturating_end();
    sideslip_mark_blend_begin();
    const core::BlendOutput<Scalar> b = g_blend.step(s);
    sideslip_mark_blend_end();
    core::Estimate<Scalar> e{};
    (void)g_saturating.estimate_at_lag(0, &e);
    g_sink = k.estimate.state.beta_rad + e.state.beta_rad + b.estimate.state.beta_rad +
             static_cast<Scalar>(sat.status & 1U);
    ++steps;
  };
  const ReplayResult r =
      replay<Scalar>([](const char*) {}, command_line_number("frames", 0), others);
  if (!r.configured) return 1;
  write_number("step-cost: frames ", r.frames);
  write_number("step-cost: estimator steps ", steps);
  return steps == 0U ? 2 : 0;
}
