// Bare-metal ECU image for qemu's MPS2 boards: the portable EcuApplication (firmware/) with its
// CAN input served by the log embedded in flash (replay_frames.hpp), output frames as candump
// lines on the semihosting stdout, a summary on its stderr, exit status through semihosting.
// Built twice: sideslip-ecu*.elf with the ECU's estimator (the fixed-lag smoother) and, with
// SIDESLIP_ECU_BLEND, sideslip-ecu-blend*.elf with the Kalman/saturating blend (ecu_blend.hpp).
//
// Command line (qemu -append "..."), for the budget run of scripts/firmware-budget:
//   frames=N      replay only the first N frames
//   iterations=N  (blend image) Gauss-Newton iterations of its saturating smoother, 1..8
//                 (default kEcuBlendIterations)
// The blend image takes its vehicle file's [vehicle], [factor_noise], [limits], [monitor] band
// and [kalman]; the saturating smoother and the blend at the core's defaults (tyre mu 1.0). A
// file that states [nonlinear], [tyre] or [blend] is refused (exit 1): the host would apply them.
// The blend image also prints its Gauss-Newton iterations and the digest of its estimator's
// unquantised lag-0 output at every step (other_estimators.hpp's OutputDigest), which the
// bit-exact tests compare with the host's.
// Exit status: 0 ok; 1 configuration rejected; 2 no output; 4 stack region exhausted;
// 3 a fault (startup.cpp).
#include <cstddef>
#include <cstdint>

#include "console.hpp"
#include "marker_definitions.hpp"
#include "replay.hpp"
#include "semihosting.hpp"
#include "startup.hpp"
#if defined(SIDESLIP_ECU_BLEND)
#include "ecu_blend.hpp"
#include "other_estimators.hpp"
#endif

#ifndef SIDESLIP_FIRMWARE_SCALAR
#error "SIDESLIP_FIRMWARE_SCALAR (float or double) must be defined by the build"
#endif

namespace sh = sideslip::baremetal::semihosting;

namespace {

using Scalar = SIDESLIP_FIRMWARE_SCALAR;
auto write_line = [](const char* line) { sh::write_stdout(line); };

#if defined(SIDESLIP_ECU_BLEND)
sideslip::baremetal::OutputDigest g_digest;

sideslip::baremetal::ReplayResult run(std::size_t frames) {
  namespace bm = sideslip::baremetal;
  const auto iterations = static_cast<int>(
      bm::command_line_number("iterations", static_cast<std::size_t>(bm::kEcuBlendIterations)));
  sideslip::firmware::BlendEcuOptions<Scalar> options;
  if (!bm::replay_blend_options<Scalar>(iterations, &options)) {
    sh::write_stderr(
        "ecu-blend: configuration refused: the vehicle file states [nonlinear], [tyre] or "
        "[blend], which this image does not carry\n");
    return {};
  }
  bm::write_number("ecu-blend: gauss-newton iterations ", static_cast<std::uint32_t>(iterations));
  auto digest = [](const sideslip::firmware::EcuStep<Scalar>& step) {
    g_digest.add(step.smoother.newest, step.smoother.status);
  };
  const bm::ReplayResult r =
      bm::replay<Scalar, bm::EcuBlendEstimator<Scalar>>(write_line, frames, digest, options);
  bm::write_number("ecu-blend: blend digest ", g_digest.value());
  return r;
}
#else
sideslip::baremetal::ReplayResult run(std::size_t frames) {
  return sideslip::baremetal::replay<Scalar>(write_line, frames);
}
#endif

}  // namespace

int sideslip::baremetal::app_main() {
  const std::size_t frames = sideslip::baremetal::command_line_number("frames", 0);
  const sideslip::baremetal::ReplayResult r = run(frames);
  const std::uint32_t stack = sideslip::baremetal::stack_high_water_bytes();
  sideslip::baremetal::write_number("firmware: frames ", r.frames);
  sideslip::baremetal::write_number("firmware: output frames ", r.outputs);
  sideslip::baremetal::write_number("firmware: stack high-water bytes ", stack);
  if (!r.configured) return 1;
  if (r.outputs == 0U && sideslip::baremetal::kReplayFrameCount > 0U) return 2;
  if (stack + 64U >= sideslip::baremetal::stack_size_bytes()) return 4;
  return 0;
}
