// The estimators the ECU does not run (the Kalman filter, the saturating smoother, the blend),
// stepped on the samples the ECU application's smoother is stepped on, with a digest of every
// output (and of the application's own fgls output, unquantised): the step-cost image
// (step_cost.cpp) counts their instructions between markers, and the digests hold every target to
// the same bits. The bare-metal images print them, the Linux cross builds'
// `ecu_replay float|double others` (tests/cross/) too, and the host computes them from
// run_ecu_offline's samples (tests/firmware/test_other_estimators.cpp); all are compared with
// tests/cross/expected/other_estimators_{float,double}.txt (the whole embedded excerpt:
// SIDESLIP_REPLAY_FRAMES = 21,000 frames, cmake/CrossReplay.cmake). A default other than fgls on
// the ECU would need exactly this: the same bits on the M4F, the M7, the Linux ECUs and the host.
#pragma once

#include <cstdint>
#include <cstring>

#include "ecu_blend.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/status.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::baremetal {

// FNV-1a, 32 bits, over the bytes of each output: any changed bit changes it (with
// probability 1 - 2^-32), and it prints as one number on a console without formatting of floats.
class OutputDigest {
 public:
  template <typename Scalar>
  void add(const core::Estimate<Scalar>& e, core::Status status) {
    add_bytes(e.state.beta_rad);
    add_bytes(e.state.yaw_rate_radps);
    add_bytes(e.beta_sigma_rad);
    add_bytes(static_cast<std::uint32_t>(status));
  }
  std::uint32_t value() const { return h_; }

 private:
  template <typename T>
  void add_bytes(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (unsigned char c : b) {
      h_ ^= c;
      h_ *= 16777619U;
    }
  }
  std::uint32_t h_{2166136261U};
};

// No instruction-count markers (the host, the Linux cross builds).
struct NoEstimatorMarkers {
  static void kalman_begin() {}
  static void kalman_end() {}
  static void saturating_begin() {}
  static void saturating_end() {}
  static void blend_begin() {}
  static void blend_end() {}
};

template <typename Scalar, std::size_t Window = 5>
class OtherEstimators {
 public:
  // The saturating smoother's default (`sideslip estimate --gn-iterations`).
  static int default_iterations() {
    return core::SaturatingConfig<Scalar>{}.gauss_newton_iterations;
  }

  // Each estimator's defaults (the saturating one with friction 1.0) on the ECU's vehicle;
  // gauss_newton_iterations for the saturating smoother, alone and in the blend.
  // The same options as the blend image's (ecu_blend.hpp).
  bool configure(const core::EstimatorConfig<Scalar>& vehicle,
                 int gauss_newton_iterations = default_iterations()) {
    const firmware::BlendEcuOptions<Scalar> o = blend_options<Scalar>(gauss_newton_iterations);
    steps_ = 0;
    return kalman_.configure(vehicle, o.kalman) == core::kStatusOk &&
           saturating_.configure(vehicle, o.saturating, Window) == core::kStatusOk &&
           blend_.configure(vehicle, o.kalman, o.saturating, o.blend) == core::kStatusOk;
  }

  // One sample (stale signals NaN, as the ECU's smoother saw them) through each estimator,
  // each between its markers; the lag-0 outputs go into the digests.
  template <typename Markers = NoEstimatorMarkers>
  void step(const core::Sample<Scalar>& s) {
    Markers::kalman_begin();
    const core::KalmanOutput<Scalar> k = kalman_.step(s);
    Markers::kalman_end();
    Markers::saturating_begin();
    const auto sat = saturating_.step(s);
    Markers::saturating_end();
    Markers::blend_begin();
    const core::BlendOutput<Scalar> b = blend_.step(s);
    Markers::blend_end();
    core::Estimate<Scalar> e{};
    (void)saturating_.estimate_at_lag(0, &e);
    kalman_digest_.add(k.estimate, k.status);
    saturating_digest_.add(e, sat.status);
    blend_digest_.add(b.estimate, b.status);
    ++steps_;
  }

  // The ECU application's own output of the same step (its smoother's lag 0), unquantised: the
  // frames it transmits are rounded to the DBC's resolution, which hides the last bits.
  void record_ecu(const core::Estimate<Scalar>& newest, core::Status status) {
    ecu_digest_.add(newest, status);
  }

  // Both of the above for one step of the replay loop (firmware::EcuStep<Scalar>: its input
  // sample, its smoother's output).
  template <typename Markers = NoEstimatorMarkers, typename EcuStep>
  void on_ecu_step(const EcuStep& step) {
    this->step<Markers>(step.input.sample);
    record_ecu(step.smoother.newest, step.smoother.status);
  }

  // The lines every target prints and tests/cross/expected/other_estimators_*.txt holds, through
  // write(label, value) printing "<label><value>\n".
  template <typename WriteNumber>
  void report(WriteNumber write) const {
    write("step-cost: estimator steps ", steps_);
    write("other-estimators: fgls digest ", ecu_digest_.value());
    write("other-estimators: kf digest ", kalman_digest_.value());
    write("other-estimators: nonlinear digest ", saturating_digest_.value());
    write("other-estimators: blend digest ", blend_digest_.value());
  }

  std::uint32_t steps() const { return steps_; }
  std::uint32_t ecu_digest() const { return ecu_digest_.value(); }
  std::uint32_t kalman_digest() const { return kalman_digest_.value(); }
  std::uint32_t saturating_digest() const { return saturating_digest_.value(); }
  std::uint32_t blend_digest() const { return blend_digest_.value(); }

 private:
  core::LinearKalmanFilter<Scalar> kalman_;
  core::SaturatingFixedLagSmoother<Scalar, Window> saturating_;
  core::KalmanSaturatingBlend<Scalar, Window> blend_;
  OutputDigest ecu_digest_;
  OutputDigest kalman_digest_;
  OutputDigest saturating_digest_;
  OutputDigest blend_digest_;
  std::uint32_t steps_{0};
};

}  // namespace sideslip::baremetal
