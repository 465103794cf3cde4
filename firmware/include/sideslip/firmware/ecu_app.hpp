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
#include <type_traits>

#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/firmware/ecu_estimator.hpp"
#include "sideslip/firmware/sample_assembler.hpp"
#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/e2e.hpp"

namespace sideslip::firmware {

// Overall state of the transmitted estimate (signal EstimateState).
enum class EstimateState : std::uint8_t {
  kValid = 0,      // fused with every input fresh and accepted
  kDegraded = 1,   // usable with care: an input stale/rejected, low speed (kinematic), warming up
  kNotUsable = 2,  // do not use: no estimate (no speed yet, solver restart failed, bad config),
                   // or the consistency monitor's model mismatch (core::is_valid)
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
  // The two verdicts below complete the mapping of hal::E2eStatus; hal/e2e.hpp's on_frame never
  // returns them (a frame after a gap is handled as a first frame; the configs are checked at
  // compile time), so they stay 0 and the summaries do not print them.
  std::uint32_t rejected_timeout{0};     // E2E reported a timeout for the frame's message
  std::uint32_t rejected_e2e_config{0};  // the message's E2E configuration is invalid
  // Timeout episodes of input messages once heard: more than their E2ETimeoutCycles without
  // new data, found by the poll on every cycle or by the next frame when it comes first (the
  // sum of the receivers' own counts). The first frame after one counts initializing.
  std::uint32_t e2e_timeouts{0};
  std::uint32_t rejected_signal{0};      // invalid value, out of range or sensor qualifier
  std::uint32_t stale_signal_cycles{0};  // sum over cycles of stale input signals
  std::uint32_t timer_steps{0};          // steps taken by the timer (trigger missing)
  std::uint32_t transmitted{0};          // output frames produced
  std::uint32_t encode_saturated{0};     // output values clamped to the DBC range
};

// The E2E receivers' policy and the staleness limits are not here: they come with each
// message from dbc/sideslip.dbc through the generated codec (kE2eMaxDeltaCounter,
// kE2eMinOkFrames, kE2eTimeoutCycles, kE2eMaxErrorsWhileValid, kStaleCycles; docs/codegen.md).
template <typename Scalar>
struct EcuConfig {
  core::EstimatorConfig<Scalar> estimator{};
  std::size_t output_lag{0};     // transmit the estimate at this lag (<= Estimator::kMaxOutputLag)
  std::int64_t cycle_us{10000};  // the estimator's sample period on the bus
  std::int64_t silence_timeout_us{100000};  // on_timer(): steps when no step for this long
  // The fixed-lag smoother's consistency monitor (its defaults: the rules and the model band a
  // user's vehicle file gets; a host may set the band its vehicle file states). An estimator with
  // monitors of its own (the blend) takes them in its Options (ecu_estimator.hpp).
  core::ConsistencyMonitorConfig<Scalar> monitor{};
};

// One output step, for hosts that want more than the frame (offline tools, tests).
template <typename Scalar>
struct EcuStep {
  core::SmootherOutput<Scalar> smoother{};
  AssembledSample<Scalar> input{};
  EstimateState state{EstimateState::kNotUsable};
  bool by_timer{false};
};

// Counts one E2E verdict that rejects a frame in its own counter; false for kOk (accepted).
constexpr bool count_e2e_rejection(hal::E2eStatus status, EcuCounters* c) {
  switch (status) {
    case hal::E2eStatus::ok:
      return false;
    case hal::E2eStatus::crc_error:
      ++c->rejected_crc;
      break;
    case hal::E2eStatus::counter_repeated:
      ++c->rejected_counter_repeated;
      break;
    case hal::E2eStatus::counter_jump:
      ++c->rejected_counter_jump;
      break;
    case hal::E2eStatus::wrong_length:
      ++c->rejected_length;
      break;
    case hal::E2eStatus::initializing:
      ++c->rejected_initializing;
      break;
    case hal::E2eStatus::timeout:
      ++c->rejected_timeout;
      break;
    case hal::E2eStatus::config_error:
      ++c->rejected_e2e_config;
      break;
  }
  return true;
}

// The generated input map (bus::EstimatorInput) and the assembler's signals are one list.
static_assert(bus::kEstimatorInputCount == kInputSignalCount);
static_assert(static_cast<int>(bus::EstimatorInput::kYawRate) ==
              static_cast<int>(InputSignal::kYawRate));
static_assert(static_cast<int>(bus::EstimatorInput::kLateralAccel) ==
              static_cast<int>(InputSignal::kLateralAccel));
static_assert(static_cast<int>(bus::EstimatorInput::kSteeringAngle) ==
              static_cast<int>(InputSignal::kSteeringAngle));
static_assert(static_cast<int>(bus::EstimatorInput::kSpeed) ==
              static_cast<int>(InputSignal::kSpeed));

// Calls around the estimator step; the bare-metal budget image marks the step there for its
// instruction counter (firmware/baremetal/replay.hpp), everywhere else they are empty.
struct NoStepMarkers {
  static void begin() {}
  static void end() {}
};

// Estimator: what each cycle steps (ecu_estimator.hpp); by default the fixed-lag smoother with its
// consistency monitor (O(1) ring, docs/consistency-monitor.md). A monitor's mismatch sets
// kStatusModelMismatch, which is not valid, so the frame says EstimateState not usable.
template <typename Scalar, std::size_t WindowLength = 5, typename StepMarkers = NoStepMarkers,
          typename EstimatorT = FixedLagEcuEstimator<Scalar, WindowLength>>
class EcuApplication {
 public:
  using Estimator = EstimatorT;
  using Options = typename Estimator::Options;
  using Step = EcuStep<Scalar>;

  // Unconfigured (every frame ignored until configure()); the E2E receivers and the
  // staleness limits are the generated ones from the start.
  EcuApplication() : tx_(static_cast<std::uint16_t>(bus::SseSideslipEstimate::kE2eDataId)) {
    set_receivers();
  }

  // An estimator that needs nothing beyond cfg (the fixed-lag smoother). One with options (the
  // blend: its tyre mu) must be given them, not a silent default.
  core::Status configure(const EcuConfig<Scalar>& cfg) {
    static_assert(std::is_empty_v<Options>, "this estimator needs its Options: configure(cfg, o)");
    return configure(cfg, Options{});
  }

  // Returns kStatusOk, or kStatusInvalidConfig (estimator().check() names the estimator's
  // field). options: what the estimator needs beyond cfg.
  core::Status configure(const EcuConfig<Scalar>& cfg, const Options& options) {
    if (cfg.output_lag > Estimator::kMaxOutputLag || cfg.cycle_us <= 0 ||
        cfg.silence_timeout_us <= 0) {
      configured_ = false;
      return core::kStatusInvalidConfig;
    }
    const core::Status s = estimator_.configure(cfg.estimator, cfg.monitor, options);
    configured_ = s == core::kStatusOk;
    if (!configured_) return s;
    cfg_ = cfg;
    set_receivers();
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
    // The input messages of the generated input map; any other ID is ignored.
    bool known = false;
    bool produced = false;
    bus::for_each_input_message([&](auto message) {
      using Message = decltype(message);
      if (!known && frame.id == Message::kId) {
        known = true;
        produced = on_input<Message>(frame, t_us, out, step);
      }
    });
    if (!known) ++counters_.ignored_id;
    return produced;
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
  const Estimator& estimator() const { return estimator_; }

  // E2E receiver diagnostics of the message that carries an input.
  const hal::E2eReceiver& e2e(InputSignal input) const { return rx_[index_of(input)]; }

 private:
  // The receiver of one input message, entirely from the generated codec.
  template <typename Message>
  static constexpr hal::E2eConfig e2e_config() {
    hal::E2eConfig c;
    c.data_id = static_cast<std::uint16_t>(Message::kE2eDataId);
    c.length = static_cast<std::uint8_t>(Message::kDlc);
    c.max_delta_counter = Message::kE2eMaxDeltaCounter;
    c.min_ok_frames = Message::kE2eMinOkFrames;
    c.max_errors_while_valid = Message::kE2eMaxErrorsWhileValid;
    c.timeout_us = static_cast<std::int64_t>(Message::kE2eTimeoutCycles) *
                   static_cast<std::int64_t>(Message::kCycleTimeMs) * 1000;
    return c;
  }
  template <typename Message>
  static constexpr std::size_t input_index() {
    static_assert(Message::kE2eProtected, "every input message is E2E protected");
    static_assert(hal::e2e_config_valid(e2e_config<Message>()),
                  "the DBC's E2E policy of an input message is one the receiver refuses");
    return static_cast<std::size_t>(Message::kInput);
  }
  void count_timeout_episode(const hal::E2eReceiver& rx, std::uint32_t before) {
    if (rx.counters().timeout != before) ++counters_.e2e_timeouts;
  }

  // E2E receivers and staleness limits of every input message, from the generated codec.
  void set_receivers() {
    for (bool& h : heard_) h = false;
    AssemblerConfig a;
    bus::for_each_input_message([&](auto message) {
      using Message = decltype(message);
      constexpr std::size_t i = input_index<Message>();
      rx_[i] = hal::E2eReceiver(e2e_config<Message>());
      a.staleness_limit_us[i] = static_cast<std::int64_t>(Message::kStaleCycles) *
                                static_cast<std::int64_t>(Message::kCycleTimeMs) * 1000;
    });
    assembler_ = SampleAssembler<Scalar>(a);
  }

  // One frame of an input message: E2E, decode, the generated conversion to the estimator
  // input, and the message's role in the cycle (generated: trigger, cycle witness or plain).
  template <typename Message>
  bool on_input(const hal::CanFrame& frame, std::int64_t t_us, hal::CanFrame* out,
                EcuStep<Scalar>* step) {
    silent_ = false;  // the bus is alive again: frames drive the cycle
    constexpr std::size_t i = input_index<Message>();
    heard_[i] = true;
    typename Message::template Values<Scalar> v;
    if (!accept<Message>(&rx_[i], frame, &v)) return false;
    bool stepped = false;
    if constexpr (Message::kInputRole == bus::InputRole::kCycleWitness) {
      stepped = step_if_trigger_missed(&seen_[i], out, step);
    }
    Scalar si{};
    if (!Message::to_input(v, steering_ratio_, &si)) {
      ++counters_.rejected_signal;
      return stepped;
    }
    assembler_.update(static_cast<InputSignal>(i), si, cycle_time_us_);
    ++counters_.accepted;
    if constexpr (Message::kInputRole == bus::InputRole::kTrigger) {
      return run_step(t_us, false, out, step);
    }
    return stepped;
  }

  // E2E check, then decode. Counts the reason of a rejection.
  template <typename Message, typename Values>
  bool accept(hal::E2eReceiver* rx, const hal::CanFrame& frame, Values* v) {
    const std::uint32_t timeouts = rx->counters().timeout;
    const hal::E2eStatus e2e = rx->on_frame(frame, cycle_time_us_);
    // A gap this cycle's poll has not seen yet (the frame comes before the cycle's step).
    count_timeout_episode(*rx, timeouts);
    if (count_e2e_rejection(e2e, &counters_)) return false;
    const hal::DecodeStatus ds = Message::decode(frame, v);
    if (ds != hal::DecodeStatus::kOk && ds != hal::DecodeStatus::kSignalNotOk) {
      ++counters_.rejected_length;
      return false;
    }
    return true;
  }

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
    for (bool& seen : seen_) seen = false;
    // A silent input message times out on the cycle grid, not only when its next frame comes.
    // Only once heard: a message that has not spoken since start-up has no gap to time out.
    for (std::size_t i = 0; i < kInputSignalCount; ++i) {
      if (!heard_[i]) continue;
      const std::uint32_t timeouts = rx_[i].counters().timeout;
      rx_[i].poll(cycle_time_us_);
      count_timeout_episode(rx_[i], timeouts);
    }
    EcuStep<Scalar>& s = *step;
    s.by_timer = by_timer;
    s.input = assembler_.assemble(cycle_time_us_);
    s.input.time_us = t_us;
    for (std::size_t i = 0; i < kInputSignalCount; ++i) {
      if ((s.input.stale_mask & (1U << i)) != 0U) ++counters_.stale_signal_cycles;
    }
    StepMarkers::begin();
    s.smoother = estimator_.step(s.input.sample);
    StepMarkers::end();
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
      estimator_.estimate_at_lag(lag, &e);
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
  SampleAssembler<Scalar> assembler_{};
  hal::E2eReceiver rx_[kInputSignalCount];  // per input message, by InputSignal
  hal::E2eSender tx_;
  EcuCounters counters_{};
  Scalar steering_ratio_{1};
  std::int64_t last_step_us_{0};  // receive time of the last step (silence fallback, reports)
  // Time on the cycle grid: the step count times the cycle. E2E timeouts and
  // staleness are judged on it, so they depend on the order of frames only.
  std::int64_t cycle_time_us_{0};
  bool have_step_{false};
  bool seen_[kInputSignalCount]{};   // cycle witnesses: a frame since the last step
  bool heard_[kInputSignalCount]{};  // a frame of the message since configure()
  bool silent_{false};  // stepping by the clock: no input frames for silence_timeout_us
  bool configured_{false};
  // Last: its monitor rings are the biggest member (the fixed-lag smoother's 2.4 KB in float, the
  // blend's two ~4.8 KB), so the rest stays within short load offsets.
  Estimator estimator_{};
};

}  // namespace sideslip::firmware
