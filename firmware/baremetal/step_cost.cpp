// Step cost of every core estimator on the bare-metal target (scripts/step-cost): the ECU
// application replays the embedded excerpt as sideslip-ecu.elf does, and each sample it steps
// its fixed-lag smoother on is also stepped through the Kalman filter, the saturating smoother
// and the blend (docs/estimators.md), each between its own pair of markers. It measures what a
// default other than fgls would cost on the ECU; it is not an ECU image (nothing is sent).
//
// Command line (qemu -append "..."): frames=N replays only the first N frames; iterations=N
// gives the saturating smoother (alone and in the blend) N Gauss-Newton iterations per step
// (1..8, default 3 as `sideslip estimate`).
// Prints the frames replayed, the estimator steps and each estimator's output digest
// (other_estimators.hpp). Exit status: 0 ok; 1 a configuration rejected; 2 no estimator step; 3 a
// fault (startup.cpp).
#include <cstddef>
#include <cstdint>

#include "console.hpp"
#include "marker_definitions.hpp"
#include "other_estimators.hpp"
#include "replay.hpp"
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

struct EstimatorMarkers {
  static void kalman_begin() { sideslip_mark_kalman_begin(); }
  static void kalman_end() { sideslip_mark_kalman_end(); }
  static void saturating_begin() { sideslip_mark_saturating_begin(); }
  static void saturating_end() { sideslip_mark_saturating_end(); }
  static void blend_begin() { sideslip_mark_blend_begin(); }
  static void blend_end() { sideslip_mark_blend_end(); }
};

// Static: the estimators are the ECU's kind of objects, not stack frames.
sideslip::baremetal::OtherEstimators<Scalar> g_others;

}  // namespace

int sideslip::baremetal::app_main() {
  const firmware::EcuConfig<Scalar> cfg = replay_config<Scalar>();
  const auto iterations = static_cast<int>(
      command_line_number("iterations", static_cast<std::size_t>(g_others.default_iterations())));
  if (!g_others.configure(cfg.estimator, iterations)) return 1;
  // After each output of the ECU's replay: the sample its smoother was just stepped on (stale
  // signals NaN, as it saw them) through the other estimators.
  auto others = [](const firmware::EcuStep<Scalar>& step) {
    g_others.on_ecu_step<EstimatorMarkers>(step);
  };
  const ReplayResult r =
      replay<Scalar>([](const char*) {}, command_line_number("frames", 0), others);
  if (!r.configured) return 1;
  write_number("step-cost: frames ", r.frames);
  g_others.report(write_number);
  return g_others.steps() == 0U ? 2 : 0;
}
