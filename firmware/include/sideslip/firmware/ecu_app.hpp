// The ECU application: CAN frames in, one sideslip estimate frame out per
// 10 ms cycle. Portable: no OS calls, no heap, no exceptions; time and frames
// are handed in by the platform (hal/ backend on Linux, a frame source on
// bare metal, a log reader on the host).
//
// Per received frame: identify the message (dbc/sideslip.dbc via the
// generated codec), check E2E (CRC, alive counter, min good frames), decode,
// check each signal (reserved invalid value, DBC range, sensor qualifiers),
// convert to SI and update the sample assembler. The accepted yaw-rate frame
// (the last message of each cycle) triggers one estimator step. If it is
// missing, the second lateral-acceleration or steering frame since the last
// step proves that a cycle passed, and the step is taken on the 10 ms grid
// before that frame is used. E2E timeouts and signal staleness are judged on
// the cycle grid (step count x 10 ms), not on receive timestamps. So the
// result depends only on the order of frames: a replay through a bus computes
// the same bits as an offline run, whatever the jitter. Only a silent bus (no
// input at all) falls back to the clock: on_timer().
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/firmware/sample_assembler.hpp"
#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/e2e.hpp"

namespace sideslip::firmware {

// Overall state of the transmitted estimate (signal EstimateState).
enum class EstimateState : std::uint8_t {
  kValid = 0,      // fused with every input fresh and accepted
  kDegraded = 1,   // usable with care: an input stale/rejected, low speed (kinematic), warming up
  kNotUsable = 2,  // do not use: no estimate (no speed yet, solver restart failed, bad config)
};

struct EcuCounters {
  std::uint32_t received{0};    // every frame handed in
  std::uint32_t accepted{0};    // input frames used
  std::uint32_t ignored_id{0};  // frames of other IDs (not an error)
  std::uint32_t rejected_crc{0};
  std::uint32_t rejected_counter_repeated{0};
  std::uint32_t rejected_counter_jump{0};
  std::uint32_t rejected_length{0};        // wrong DLC, remote or error frame
  std::uint32_t rejected_initializing{0};  // good frame while E2E re-validates
  std::uint32_t rejected_signal{0};        // invalid value, out of range or sensor qualifier
  std::uint32_t stale_signal_cycles{0};    // sum over cycles of stale input signals
  std::uint32_t timer_steps{0};            // steps taken by the timer (trigger missing)
  std::uint32_t transmitted{0};            // output frames produced
  std::uint32_t encode_saturated{0};       // output values clamped to the DBC range
};

template <typename Scalar>
struct EcuConfig {
  core::EstimatorConfig<Scalar> estimator{};
  AssemblerConfig assembler{};
  std::size_t output_lag{0};                // transmit the estimate at this lag (< window)
  std::int64_t cycle_us{10000};             // the estimator's sample period on the bus
  std::int64_t silence_timeout_us{100000};  // on_timer(): steps when no step for this long
  std::uint8_t e2e_max_delta_counter{2};
  std::uint8_t e2e_min_ok_frames{2};
  std::uint8_t e2e_timeout_cycles{3};
};

// One output step, for hosts that want more than the frame (offline tools, tests).
template <typename Scalar>
struct EcuStep {
  core::SmootherOutput<Scalar> smoother{};
  AssembledSample<Scalar> input{};
  EstimateState state{EstimateState::kNotUsable};
  bool by_timer{false};
};

template <typename Scalar, std::size_t WindowLength = 5>
class EcuApplication {
 public:
  using Smoother = core::FixedLagSmoother<Scalar, WindowLength>;

  EcuApplication()
      : yaw_rx_(e2e_config<bus::EscYawRate>(2, 2, 3)),
        ay_rx_(e2e_config<bus::EscLateralAccel>(2, 2, 3)),
        steer_rx_(e2e_config<bus::SasSteeringAngle>(2, 2, 3)),
        speed_rx_(e2e_config<bus::EscVehicleSpeed>(2, 2, 3)),
        tx_(static_cast<std::uint16_t>(bus::SseSideslipEstimate::kE2eDataId)) {}

  // Returns kStatusOk, or kStatusInvalidConfig (smoother().check() names the field).
  core::Status configure(const EcuConfig<Scalar>& cfg) {
    if (cfg.output_lag >= WindowLength || cfg.cycle_us <= 0 || cfg.silence_timeout_us <= 0) {
      configured_ = false;
      return core::kStatusInvalidConfig;
    }
    const core::Status s = smoother_.configure(cfg.estimator);
    configured_ = s == core::kStatusOk;
    if (!configured_) return s;
    cfg_ = cfg;
    assembler_ = SampleAssembler<Scalar>(cfg.assembler);
    yaw_rx_ = hal::E2eReceiver(e2e_config<bus::EscYawRate>(cfg));
    ay_rx_ = hal::E2eReceiver(e2e_config<bus::EscLateralAccel>(cfg));
    steer_rx_ = hal::E2eReceiver(e2e_config<bus::SasSteeringAngle>(cfg));
    speed_rx_ = hal::E2eReceiver(e2e_config<bus::EscVehicleSpeed>(cfg));
    steering_ratio_ = cfg.estimator.vehicle.steering_ratio;
    have_step_ = false;
    cycle_time_us_ = 0;
    return core::kStatusOk;
  }

  // Handles one received frame at t_us. Returns true when it produced an
  // output frame in *out (and the step in *step when non-null).
  bool on_frame(const hal::CanFrame& frame, std::int64_t t_us, hal::CanFrame* out,
                EcuStep<Scalar>* step = nullptr) {
    ++counters_.received;
    if (!configured_ || frame.extended) {
      ++counters_.ignored_id;
      return false;
    }
    if (frame.id == bus::EscYawRate::kId || frame.id == bus::EscLateralAccel::kId ||
        frame.id == bus::SasSteeringAngle::kId || frame.id == bus::EscVehicleSpeed::kId) {
      silent_ = false;  // the bus is alive again: frames drive the cycle
    }
    switch (frame.id) {
      case bus::EscYawRate::kId: {
        bus::EscYawRate::Values<Scalar> v;
        if (!accept(&yaw_rx_, frame, &v)) return false;
        if (v.yaw_rate_status != hal::SignalStatus::kOk || v.yaw_rate_qualifier != 0U) {
          ++counters_.rejected_signal;
          return false;
        }
        assembler_.update(InputSignal::kYawRate, hal::degps_to_radps(v.yaw_rate_degps),
                          cycle_time_us_);
        ++counters_.accepted;
        return run_step(t_us, false, out, step);
      }
      case bus::EscLateralAccel::kId: {
        bus::EscLateralAccel::Values<Scalar> v;
        if (!accept(&ay_rx_, frame, &v)) return false;
        const bool stepped = step_if_trigger_missed(&seen_lateral_accel_, out, step);
        if (v.lateral_accel_status != hal::SignalStatus::kOk) {
          ++counters_.rejected_signal;
          return stepped;
        }
        assembler_.update(InputSignal::kLateralAccel, v.lateral_accel_mps2, cycle_time_us_);
        ++counters_.accepted;
        return stepped;
      }
      case bus::SasSteeringAngle::kId: {
        bus::SasSteeringAngle::Values<Scalar> v;
        if (!accept(&steer_rx_, frame, &v)) return false;
        const bool stepped = step_if_trigger_missed(&seen_steering_, out, step);
        if (v.steering_angle_status != hal::SignalStatus::kOk || !v.steering_angle_calibrated) {
          ++counters_.rejected_signal;
          return stepped;
        }
        // Hand-wheel angle -> road-wheel angle through the steering ratio.
        assembler_.update(InputSignal::kSteeringAngle,
                          hal::deg_to_rad(v.steering_angle_deg) / steering_ratio_, cycle_time_us_);
        ++counters_.accepted;
        return stepped;
      }
      case bus::EscVehicleSpeed::kId: {
        bus::EscVehicleSpeed::Values<Scalar> v;
        if (!accept(&speed_rx_, frame, &v)) return false;
        // Reverse driving is outside the model: treat as not fusable (speed 0).
        if (v.vehicle_speed_status != hal::SignalStatus::kOk || v.vehicle_direction == 3U) {
          ++counters_.rejected_signal;
          return false;
        }
        const Scalar u =
            v.vehicle_direction == 2U ? Scalar(0) : hal::kph_to_mps(v.vehicle_speed_kph);
        assembler_.update(InputSignal::kSpeed, u, cycle_time_us_);
        ++counters_.accepted;
        return false;
      }
      default:
        ++counters_.ignored_id;
        return false;
    }
  }

  // Call periodically with the platform clock (same time base as the frames).
  // Once the bus has been silent for silence_timeout_us, steps once per cycle
  // of the clock so that the output goes on and reports its inputs stale (a
  // silent bus is a fault; these steps depend on the clock, not on frames).
  bool on_timer(std::int64_t now_us, hal::CanFrame* out, EcuStep<Scalar>* step = nullptr) {
    if (!configured_ || !have_step_) return false;
    if (!silent_) {
      if (now_us - last_step_us_ < cfg_.silence_timeout_us) return false;
      silent_ = true;
    } else if (now_us - last_step_us_ < cfg_.cycle_us) {
      return false;
    }
    ++counters_.timer_steps;
    return run_step(now_us, true, out, step);
  }

  const EcuCounters& counters() const { return counters_; }
  const Smoother& smoother() const { return smoother_; }

  // E2E receiver diagnostics per input message.
  const hal::E2eReceiver& yaw_rate_e2e() const { return yaw_rx_; }
  const hal::E2eReceiver& lateral_accel_e2e() const { return ay_rx_; }
  const hal::E2eReceiver& steering_e2e() const { return steer_rx_; }
  const hal::E2eReceiver& speed_e2e() const { return speed_rx_; }

 private:
  template <typename Message>
  static hal::E2eConfig e2e_config(std::uint8_t max_delta, std::uint8_t min_ok,
                                   std::uint8_t timeout_cycles) {
    hal::E2eConfig c;
    c.data_id = static_cast<std::uint16_t>(Message::kE2eDataId);
    c.length = static_cast<std::uint8_t>(Message::kDlc);
    c.max_delta_counter = max_delta;
    c.min_ok_frames = min_ok;
    c.timeout_us = static_cast<std::int64_t>(timeout_cycles) *
                   static_cast<std::int64_t>(Message::kCycleTimeMs) * 1000;
    return c;
  }
  template <typename Message>
  static hal::E2eConfig e2e_config(const EcuConfig<Scalar>& cfg) {
    return e2e_config<Message>(cfg.e2e_max_delta_counter, cfg.e2e_min_ok_frames,
                               cfg.e2e_timeout_cycles);
  }

  // E2E check, then decode. Counts the reason of a rejection.
  template <typename Values>
  bool accept(hal::E2eReceiver* rx, const hal::CanFrame& frame, Values* v) {
    switch (rx->on_frame(frame, cycle_time_us_)) {
      case hal::E2eStatus::ok:
        break;
      case hal::E2eStatus::crc_error:
        ++counters_.rejected_crc;
        return false;
      case hal::E2eStatus::counter_repeated:
        ++counters_.rejected_counter_repeated;
        return false;
      case hal::E2eStatus::counter_jump:
        ++counters_.rejected_counter_jump;
        return false;
      case hal::E2eStatus::wrong_length:
        ++counters_.rejected_length;
        return false;
      default:
        ++counters_.rejected_initializing;
        return false;
    }
    using Message = typename MessageOf<Values>::type;
    const hal::DecodeStatus ds = Message::decode(frame, v);
    if (ds != hal::DecodeStatus::kOk && ds != hal::DecodeStatus::kSignalNotOk) {
      ++counters_.rejected_length;
      return false;
    }
    return true;
  }

  template <typename V>
  struct MessageOf;
  template <typename S>
  struct MessageOf<bus::EscYawRate::Values<S>> {
    using type = bus::EscYawRate;
  };
  template <typename S>
  struct MessageOf<bus::EscLateralAccel::Values<S>> {
    using type = bus::EscLateralAccel;
  };
  template <typename S>
  struct MessageOf<bus::SasSteeringAngle::Values<S>> {
    using type = bus::SasSteeringAngle;
  };
  template <typename S>
  struct MessageOf<bus::EscVehicleSpeed::Values<S>> {
    using type = bus::EscVehicleSpeed;
  };

  // A second frame of a 10 ms message since the last step: the trigger of the
  // previous cycle is missing, so take that cycle's step now, on the grid.
  bool step_if_trigger_missed(bool* seen, hal::CanFrame* out, EcuStep<Scalar>* step) {
    bool stepped = false;
    if (*seen && have_step_) {
      ++counters_.timer_steps;
      stepped = run_step(last_step_us_ + cfg_.cycle_us, true, out, step);
    }
    *seen = true;
    return stepped;
  }

  bool run_step(std::int64_t t_us, bool by_timer, hal::CanFrame* out, EcuStep<Scalar>* step) {
    // Built in the caller's EcuStep when it wants one: no copy of the whole step afterwards.
    if (step != nullptr) return run_step_into(t_us, by_timer, out, step);
    EcuStep<Scalar> local;
    return run_step_into(t_us, by_timer, out, &local);
  }

  // Assigns every field of *step.
  bool run_step_into(std::int64_t t_us, bool by_timer, hal::CanFrame* out, EcuStep<Scalar>* step) {
    seen_lateral_accel_ = false;
    seen_steering_ = false;
    EcuStep<Scalar>& s = *step;
    s.by_timer = by_timer;
    s.input = assembler_.assemble(cycle_time_us_);
    s.input.time_us = t_us;
    for (std::size_t i = 0; i < kInputSignalCount; ++i) {
      if ((s.input.stale_mask & (1U << i)) != 0U) ++counters_.stale_signal_cycles;
    }
    s.smoother = smoother_.step(s.input.sample);
    s.state = classify(s.smoother.status, s.input.stale_mask);
    last_step_us_ = t_us;
    cycle_time_us_ += cfg_.cycle_us;
    have_step_ = true;
    if (out != nullptr) {
      encode_output(s, out);
      ++counters_.transmitted;
    }
    return out != nullptr;
  }

  static EstimateState classify(core::Status st, std::uint8_t stale_mask) {
    if (!core::is_valid(st)) return EstimateState::kNotUsable;
    // Without both measurements the window only predicts: not usable.
    const std::uint8_t measurements =
        signal_bit(InputSignal::kYawRate) | signal_bit(InputSignal::kLateralAccel);
    if ((stale_mask & measurements) == measurements) return EstimateState::kNotUsable;
    if (st == core::kStatusOk && stale_mask == 0U) return EstimateState::kValid;
    return EstimateState::kDegraded;
  }

  void encode_output(const EcuStep<Scalar>& s, hal::CanFrame* out) {
    core::Estimate<Scalar> e = s.smoother.newest;
    if (s.smoother.window_samples > 0) {
      const std::size_t lag = cfg_.output_lag < s.smoother.window_samples
                                  ? cfg_.output_lag
                                  : s.smoother.window_samples - 1;
      smoother_.estimate_at_lag(lag, &e);
    }
    bus::SseSideslipEstimate::Values<Scalar> v;
    v.estimate_state = static_cast<std::uint8_t>(s.state);
    v.low_speed_mode = (s.smoother.status & core::kStatusLowSpeed) != 0U;
    v.window_restarted = (s.smoother.status & core::kStatusRestarted) != 0U;
    const std::uint8_t stale = s.input.stale_mask;
    v.yaw_rate_stale = (stale & signal_bit(InputSignal::kYawRate)) != 0U;
    v.lateral_accel_stale = (stale & signal_bit(InputSignal::kLateralAccel)) != 0U;
    v.steering_angle_stale = (stale & signal_bit(InputSignal::kSteeringAngle)) != 0U;
    v.vehicle_speed_stale = (stale & signal_bit(InputSignal::kSpeed)) != 0U;
    v.sideslip_angle_deg = hal::rad_to_deg(e.state.beta_rad);
    v.estimated_yaw_rate_degps = hal::radps_to_degps(e.state.yaw_rate_radps);
    v.sideslip_angle_sigma_deg = hal::rad_to_deg(e.beta_sigma_rad);
    if (s.state == EstimateState::kNotUsable) {
      v.sideslip_angle_status = hal::SignalStatus::kInvalid;
      v.estimated_yaw_rate_status = hal::SignalStatus::kInvalid;
      v.sideslip_angle_sigma_status = hal::SignalStatus::kInvalid;
    }
    if (bus::SseSideslipEstimate::encode(v, out) == hal::EncodeStatus::kSaturated) {
      ++counters_.encode_saturated;
    }
    tx_.protect(out);
  }

  EcuConfig<Scalar> cfg_{};
  Smoother smoother_{};
  SampleAssembler<Scalar> assembler_{};
  hal::E2eReceiver yaw_rx_;
  hal::E2eReceiver ay_rx_;
  hal::E2eReceiver steer_rx_;
  hal::E2eReceiver speed_rx_;
  hal::E2eSender tx_;
  EcuCounters counters_{};
  Scalar steering_ratio_{1};
  std::int64_t last_step_us_{0};  // receive time of the last step (silence fallback, reports)
  // Time on the cycle grid: the step count times the cycle. E2E timeouts and
  // staleness are judged on it, so they depend on the order of frames only.
  std::int64_t cycle_time_us_{0};
  bool have_step_{false};
  bool seen_lateral_accel_{false};  // since the last step
  bool seen_steering_{false};
  bool silent_{false};  // stepping by the clock: no input frames for silence_timeout_us
  bool configured_{false};
};

}  // namespace sideslip::firmware
