// The ECU replay loop shared by the bare-metal image (main.cpp) and the Linux cross test
// program (tests/cross/): EcuApplication over the embedded frames, exactly as the host's
// run_ecu_offline() drives it (on_timer() then on_frame() for every frame, in order), every
// output frame written as one candump line ("(sec.usec) can0 ID#HEX", as canlog writes it), so
// the output diffs byte for byte against `sideslip estimate --log ... --output-log`.
// No printf: newlib-nano's printf allocates and drags in locale code; this formats by hand.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ecu_blend.hpp"
#include "replay_calibration.hpp"  // generated from the vehicle file
#include "replay_frames.hpp"
#include "sideslip/firmware/ecu_app.hpp"
#if defined(SIDESLIP_CAR_LAYOUT)
#include "sideslip/car/car_layout.hpp"  // the build's car layout (cmake/CarLayout.cmake)
#include "sideslip/firmware/car_bus.hpp"
#endif

#include "markers.hpp"  // the instruction counter's marker functions

namespace sideslip::baremetal {

template <typename Scalar>
firmware::EcuConfig<Scalar> replay_config() {
  namespace cal = calibration;
  auto s = [](double x) { return static_cast<Scalar>(x); };  // as estimator_config_as()
  firmware::EcuConfig<Scalar> c;
  core::EstimatorConfig<Scalar>& e = c.estimator;
  e.vehicle.mass_kg = s(cal::k_mass_kg);
  e.vehicle.yaw_inertia_kgm2 = s(cal::k_yaw_inertia_kgm2);
  e.vehicle.cog_to_front_axle_m = s(cal::k_cog_to_front_axle_m);
  e.vehicle.cog_to_rear_axle_m = s(cal::k_cog_to_rear_axle_m);
  e.vehicle.cornering_stiffness_front_npr = s(cal::k_cornering_stiffness_front_npr);
  e.vehicle.cornering_stiffness_rear_npr = s(cal::k_cornering_stiffness_rear_npr);
  e.vehicle.steering_ratio = s(cal::k_steering_ratio);
  e.noise.beta_dynamics_rad = s(cal::k_beta_dynamics_rad);
  e.noise.yaw_rate_dynamics_radps = s(cal::k_yaw_rate_dynamics_radps);
  e.noise.yaw_rate_meas_radps = s(cal::k_yaw_rate_meas_radps);
  e.noise.lateral_accel_mps2 = s(cal::k_lateral_accel_mps2);
  e.noise.initial_prior = s(cal::k_initial_prior);
  e.noise.window_prior = s(cal::k_window_prior);
  e.limits.min_speed_mps = s(cal::k_min_speed_mps);
  e.limits.max_speed_mps = s(cal::k_max_speed_mps);
  e.limits.max_steering_angle_rad = s(cal::k_max_steering_angle_rad);
  e.limits.max_lateral_accel_mps2 = s(cal::k_max_lateral_accel_mps2);
  e.limits.max_yaw_rate_radps = s(cal::k_max_yaw_rate_radps);
  e.sample_period_s = s(cal::k_sample_period_s);
  // The file's [monitor] keys, as tools/host/vehicle_file.hpp apply_file_model_band sets them
  // for `sideslip-ecu` (absent: the core's defaults, the friction gate off).
  if constexpr (cal::k_has_model_sigma_base_rad) {
    c.monitor.model_sigma_base_rad = s(cal::k_model_sigma_base_rad);
  }
  if constexpr (cal::k_has_model_sigma_rear_slip_fraction) {
    c.monitor.model_sigma_rear_slip_fraction = s(cal::k_model_sigma_rear_slip_fraction);
  }
  if constexpr (cal::k_has_road_mu) c.monitor.friction_mu = s(cal::k_road_mu);
  e.prior_mode = core::PriorMode::kPaper;  // `sideslip estimate` default
  c.output_lag = 0;                        // --transmit-lag default
  c.cycle_us = cal::k_cycle_us;
  return c;
}

// The blend's options from the vehicle file (ecu_blend.hpp's blend_options with its [kalman] keys
// and its [monitor] band on both components' monitors, as tools/host/vehicle_file.cpp and
// `sideslip estimate --estimator blend` apply them), for the blend image and the Linux cross
// replay. False when the file states [nonlinear], [tyre] or [blend], which they do not carry (the
// host would apply them): the caller refuses to run.
template <typename Scalar>
bool replay_blend_options(int gauss_newton_iterations, firmware::BlendEcuOptions<Scalar>* o) {
  namespace cal = calibration;
  if constexpr (cal::k_has_saturating_tables) return false;
  auto s = [](double x) { return static_cast<Scalar>(x); };
  *o = blend_options<Scalar>(gauss_newton_iterations);
  core::KalmanConfig<Scalar>& k = o->kalman;
  k.process_noise = cal::k_kalman_process_noise_diagonal ? core::ProcessNoiseModel::kDiagonal
                                                         : core::ProcessNoiseModel::kSteering;
  if constexpr (cal::k_has_kalman_steering_noise_rad) {
    k.steering_noise_rad = s(cal::k_kalman_steering_noise_rad);
  }
  if constexpr (cal::k_has_kalman_beta_process_rad) {
    k.beta_process_rad = s(cal::k_kalman_beta_process_rad);
  }
  if constexpr (cal::k_has_kalman_yaw_rate_process_radps) {
    k.yaw_rate_process_radps = s(cal::k_kalman_yaw_rate_process_radps);
  }
  if constexpr (cal::k_has_kalman_lateral_accel_meas_mps2) {
    k.lateral_accel_meas_mps2 = s(cal::k_kalman_lateral_accel_meas_mps2);
  }
  if constexpr (cal::k_has_kalman_yaw_rate_meas_radps) {
    k.yaw_rate_meas_radps = s(cal::k_kalman_yaw_rate_meas_radps);
  }
  if constexpr (cal::k_has_kalman_initial_sigma) k.initial_sigma = s(cal::k_kalman_initial_sigma);
  for (core::ConsistencyMonitorConfig<Scalar>* m :
       {static_cast<core::ConsistencyMonitorConfig<Scalar>*>(&o->kalman.monitor),
        static_cast<core::ConsistencyMonitorConfig<Scalar>*>(&o->saturating.monitor)}) {
    if constexpr (cal::k_has_model_sigma_base_rad) {
      m->model_sigma_base_rad = s(cal::k_model_sigma_base_rad);
    }
    if constexpr (cal::k_has_model_sigma_rear_slip_fraction) {
      m->model_sigma_rear_slip_fraction = s(cal::k_model_sigma_rear_slip_fraction);
    }
  }
  return true;
}

// One candump line, at most 64 characters with the newline.
struct LineBuffer {
  char text[64];
  std::size_t len{0};
  void put(char c) {
    if (len + 1 < sizeof(text)) text[len++] = c;
  }
  void decimal(std::uint64_t v, int width) {  // zero-padded to width
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + static_cast<int>(v % 10U));
      v /= 10U;
    } while (v != 0U && n < 20);
    for (int i = n; i < width; ++i) put('0');
    while (n > 0) put(digits[--n]);
  }
  void hex(std::uint32_t v, int digits) {
    static const char kHex[] = "0123456789ABCDEF";
    for (int i = digits - 1; i >= 0; --i) put(kHex[(v >> (4 * i)) & 0xFU]);
  }
  const char* c_str() {
    text[len] = '\0';
    return text;
  }
};

// noinline: the output formatting (a 64-bit division by 10^6 among others) is the platform's,
// not the application's; inlined, GCC hoists parts of it into the measured frame regions.
__attribute__((noinline)) inline void format_candump(const hal::CanFrame& f, std::int64_t t_us,
                                                     LineBuffer* b) {
  const auto t = static_cast<std::uint64_t>(t_us < 0 ? 0 : t_us);
  b->len = 0;
  b->put('(');
  b->decimal(t / 1000000U, 10);
  b->put('.');
  b->decimal(t % 1000000U, 6);
  b->put(')');
  b->put(' ');
  for (char c : {'c', 'a', 'n', '0', ' '}) b->put(c);
  b->hex(f.id, f.extended ? 8 : 3);
  b->put('#');
  for (std::size_t i = 0; i < f.len && i < hal::kCanMaxPayload; ++i) b->hex(f.data[i], 2);
  b->put('\n');
}

struct ReplayResult {
  std::uint32_t frames{0};
  std::uint32_t outputs{0};
  bool configured{false};
};

// The step markers inside the application's cycle: the cost of one estimator step alone.
struct BudgetStepMarkers {
  static void begin() { sideslip_mark_step_begin(); }
  static void end() { sideslip_mark_step_end(); }
};

// Called after every output frame with the step behind it (the default does nothing).
struct NoStepHook {
  template <typename Step>
  void operator()(const Step& /*step*/) const {}
};

// Replays the first frame_limit frames (all when 0). Write: void(const char* nul_terminated).
// on_step: void(const firmware::EcuStep<Scalar>&) after each output, outside the measured
// regions (the step-cost image steps its other estimators there). Estimator: the application's
// (firmware/ecu_estimator.hpp; the fixed-lag smoother by default), configured with options (no
// default: the overload below, without them, exists only for an estimator that has none, so the
// blend cannot run on silently default settings). The app is static (the budget counts it as RAM,
// not stack). noinline: scripts/firmware-budget roots the cycle's stack at this function's node of
// the call graph (the overload below is always inlined, so it is the only node).
template <typename Scalar, typename Estimator = firmware::FixedLagEcuEstimator<Scalar, 5>,
          typename Write, typename OnStep = NoStepHook>
__attribute__((noinline)) ReplayResult replay(Write write, std::size_t frame_limit, OnStep on_step,
                                              const typename Estimator::Options& options) {
  using App = firmware::EcuApplication<Scalar, 5, BudgetStepMarkers, Estimator>;
  static App app;
  ReplayResult r;
  const firmware::EcuConfig<Scalar> cfg = replay_config<Scalar>();
  if (app.configure(cfg, options) != core::kStatusOk) return r;
  r.configured = true;
  const std::size_t n =
      frame_limit == 0 || frame_limit > kReplayFrameCount ? kReplayFrameCount : frame_limit;
  LineBuffer line;
  hal::CanFrame out;
  firmware::EcuStep<Scalar> step;
  auto emit = [&]() {
    sideslip_mark_cycle_end();
    ++r.outputs;
    format_candump(out, step.input.time_us, &line);
    write(line.c_str());
    on_step(step);
  };
  hal::CanFrame f;  // the bus driver's receive buffer
#if defined(SIDESLIP_CAR_LAYOUT)
  // The car's own frames: through CarBusEcu, as `sideslip estimate --log --inputs` runs them.
  static firmware::CarBusEcu<App> front(&car::kLayout, calibration::k_steering_ratio,
                                        calibration::k_sample_period_s);
  for (std::size_t i = 0; i < n; ++i) {
    const ReplayFrame& rf = kReplayFrames[i];
    f.id = rf.id;
    f.len = rf.len;
    for (std::size_t k = 0; k < hal::kCanMaxPayload; ++k) f.data[k] = k < rf.len ? rf.data[k] : 0U;
    front.on_frame(
        &app, f, rf.t_us,
        [&](const hal::CanFrame& o) {
          out = o;
          emit();
        },
        &step);
    ++r.frames;
  }
  return r;
#endif
  for (std::size_t i = 0; i < n; ++i) {
    const ReplayFrame& rf = kReplayFrames[i];
    f.id = rf.id;
    f.len = rf.len;
    for (std::size_t k = 0; k < hal::kCanMaxPayload; ++k) f.data[k] = k < rf.len ? rf.data[k] : 0U;
    const std::int64_t t = rf.t_us;
    sideslip_mark_frame_begin();
    while (app.on_timer(t, &out, &step)) {
      sideslip_mark_frame_end();
      emit();
      sideslip_mark_frame_begin();
    }
    const bool sent = app.on_frame(f, t, &out, &step);
    sideslip_mark_frame_end();
    if (sent) emit();
    ++r.frames;
  }
  return r;
}

// The replay of an estimator without options (the fixed-lag smoother's).
template <typename Scalar, typename Estimator = firmware::FixedLagEcuEstimator<Scalar, 5>,
          typename Write, typename OnStep = NoStepHook>
__attribute__((always_inline)) inline ReplayResult replay(Write write, std::size_t frame_limit,
                                                          OnStep on_step = {}) {
  static_assert(std::is_empty_v<typename Estimator::Options>,
                "replay: this estimator has options; pass them");
  return replay<Scalar, Estimator>(write, frame_limit, on_step, typename Estimator::Options{});
}

}  // namespace sideslip::baremetal
