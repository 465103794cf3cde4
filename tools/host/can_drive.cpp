#include "host/can_drive.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "dbc/dbc_parser.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/e2e.hpp"

namespace sideslip::host {

namespace {

constexpr double kRadToDeg = 57.295779513082320876798;

std::int64_t to_us(double t_s) {
  return static_cast<std::int64_t>(std::llround(t_s * 1e6));
}

template <typename Message, typename Values>
canlog::LogFrame make_frame(const Values& values, hal::E2eSender* sender, std::int64_t t_us,
                            const std::string& iface, std::size_t row) {
  canlog::LogFrame lf;
  lf.interface_name = iface;
  lf.timed.timestamp_us = t_us;
  const hal::EncodeStatus es = Message::encode(values, &lf.timed.frame);
  if (es == hal::EncodeStatus::kRejected || es == hal::EncodeStatus::kNullArgument) {
    throw InputError(
        fmt::format("row {}: {} could not be encoded (non-finite value)", row + 1, Message::kName));
  }
  if (sender->protect(&lf.timed.frame) != hal::E2eProtectStatus::ok) {
    throw InputError(fmt::format("row {}: {} could not be E2E-protected", row + 1, Message::kName));
  }
  return lf;
}

// With o.refuse_out_of_range_in set, throws when value is outside Message's signal's DBC range.
template <typename Message>
void check_in_dbc_range(const ConvertOptions& o, const char* signal, double value, double scale,
                        const char* file, std::size_t row) {
  if (o.refuse_out_of_range_in.empty()) return;
  for (const hal::SignalDescriptor& sd : Message::kSignals) {
    if (std::string(sd.name) != signal) continue;
    if (value >= sd.minimum && value <= sd.maximum) return;
    throw InputError(fmt::format(
        "{}/{}:{}: {:.9g} is outside the range of {}.{} in the DBC ([{}, {}] after the unit "
        "conversion x{:.9g}): a frame cannot carry it, and clamping would make it look valid "
        "(nothing written)",
        o.refuse_out_of_range_in, file, row + 1, value / scale, Message::kName, signal, sd.minimum,
        sd.maximum, scale));
  }
}

}  // namespace

std::vector<canlog::LogFrame> convert_to_frames(const Dataset& d, const VehicleFile& v,
                                                const ConvertOptions& o) {
  using bus::EscLateralAccel;
  using bus::EscVehicleSpeed;
  using bus::EscYawRate;
  using bus::SasSteeringAngle;
  hal::E2eSender yaw_tx(static_cast<std::uint16_t>(EscYawRate::kE2eDataId));
  hal::E2eSender ay_tx(static_cast<std::uint16_t>(EscLateralAccel::kE2eDataId));
  hal::E2eSender steer_tx(static_cast<std::uint16_t>(SasSteeringAngle::kE2eDataId));
  hal::E2eSender speed_tx(static_cast<std::uint16_t>(EscVehicleSpeed::kE2eDataId));
  const double ratio = v.estimator.vehicle.steering_ratio;
  const double dt = v.estimator.sample_period_s;
  const auto speed_every =
      static_cast<std::size_t>(std::llround(EscVehicleSpeed::kCycleTimeMs * 1e-3 / dt));
  std::vector<canlog::LogFrame> frames;
  frames.reserve(d.size() * 4);
  double prev_swa_deg = d.size() ? d.steering_angle_rad[0] * ratio * kRadToDeg : 0.0;
  check_log_times(d,
                  o.refuse_out_of_range_in.empty() ? std::string(".") : o.refuse_out_of_range_in);
  for (std::size_t k = 0; k < d.size(); ++k) {
    const std::int64_t t0 = to_us(d.t_s[k]);
    if (speed_every == 0 || k % speed_every == 0) {
      EscVehicleSpeed::Values<double> s;
      s.vehicle_speed_kph = hal::mps_to_kph(d.speed_mps[k]);
      // A negative speed (noise at standstill, reversing) is sent as 0 km/h, standstill, as the
      // estimators do not fuse it either; only a speed above the signal's range is refused.
      check_in_dbc_range<EscVehicleSpeed>(o, "VehicleSpeed", std::max(s.vehicle_speed_kph, 0.0),
                                          hal::mps_to_kph(1.0), "vx.txt", k);
      s.vehicle_direction = d.speed_mps[k] > 0.0 ? 1U : 0U;  // forward / standstill
      frames.push_back(
          make_frame<EscVehicleSpeed>(s, &speed_tx, t0 + o.speed_phase_us, o.interface_name, k));
    }
    SasSteeringAngle::Values<double> st;
    const double swa_deg = d.steering_angle_rad[k] * ratio * kRadToDeg;
    st.steering_angle_deg = swa_deg;
    check_in_dbc_range<SasSteeringAngle>(o, "SteeringAngle", swa_deg, ratio * kRadToDeg,
                                         "delta.txt", k);
    st.steering_angle_calibrated = true;
    st.steering_angle_speed_degps = std::fabs(swa_deg - prev_swa_deg) / dt;
    prev_swa_deg = swa_deg;
    frames.push_back(
        make_frame<SasSteeringAngle>(st, &steer_tx, t0 + o.steering_phase_us, o.interface_name, k));
    EscLateralAccel::Values<double> a;
    a.lateral_accel_mps2 = d.lateral_accel_mps2[k];
    check_in_dbc_range<EscLateralAccel>(o, "LateralAccel", a.lateral_accel_mps2, 1.0, "ayCG.txt",
                                        k);
    a.longitudinal_accel_status = hal::SignalStatus::kInvalid;  // not in the text layout
    frames.push_back(
        make_frame<EscLateralAccel>(a, &ay_tx, t0 + o.lateral_accel_phase_us, o.interface_name, k));
    EscYawRate::Values<double> y;
    y.yaw_rate_degps = hal::radps_to_degps(d.yaw_rate_radps[k]);
    check_in_dbc_range<EscYawRate>(o, "YawRate", y.yaw_rate_degps, hal::radps_to_degps(1.0),
                                   "yawRate.txt", k);
    y.yaw_rate_qualifier = 0U;
    frames.push_back(
        make_frame<EscYawRate>(y, &yaw_tx, t0 + o.yaw_rate_phase_us, o.interface_name, k));
  }
  return frames;
}

void check_dbc_matches_build(const std::string& dbc_path) {
  const dbc::ParseResult r = dbc::parse_dbc_file(dbc_path);
  if (r.error) throw InputError(dbc::format_error(dbc_path, *r.error));
  const dbc::Database& db = *r.database;
  std::string problem;
  bus::for_each_message([&](auto m) {
    using M = decltype(m);
    if (!problem.empty()) return;
    const dbc::Message* msg = db.find_message(M::kId, M::kExtended);
    if (msg == nullptr) {
      problem = fmt::format("{}:0: message {} (0x{:X}) of this build is missing", dbc_path,
                            M::kName, M::kId);
      return;
    }
    if (msg->dlc != M::kDlc || msg->signals.size() != M::kSignalCount) {
      problem = fmt::format("{}:{}:{}: message {} differs from this build (DLC or signal count)",
                            dbc_path, msg->location.line, msg->location.column, M::kName);
      return;
    }
    for (const hal::SignalDescriptor& sd : M::kSignals) {
      const dbc::Signal* s = msg->find_signal(sd.name);
      const bool same = s != nullptr && s->start_bit == sd.layout.start_bit &&
                        s->length == sd.layout.length && s->is_signed == sd.layout.is_signed &&
                        (s->byte_order == dbc::ByteOrder::kBigEndian) ==
                            (sd.layout.byte_order == hal::ByteOrder::kBigEndian) &&
                        s->factor == sd.factor && s->offset == sd.offset;
      if (!same) {
        const dbc::Location loc = s != nullptr ? s->location : msg->location;
        problem = fmt::format(
            "{}:{}:{}: signal {}.{} differs from the codec this build was "
            "generated from (rebuild after changing the DBC)",
            dbc_path, loc.line, loc.column, M::kName, sd.name);
        return;
      }
    }
  });
  if (!problem.empty()) throw InputError(problem);
}

namespace {

// for_each_frame(fn) calls fn(const hal::TimedCanFrame&) for every frame of the log, in order;
// frames_hint: about how many (for reserving the rows).
// The application's configuration from the vehicle file, as every offline run and check takes it.
template <typename Scalar>
firmware::EcuConfig<Scalar> ecu_config(const VehicleFile& v, core::PriorMode mode,
                                       std::size_t transmit_lag) {
  firmware::EcuConfig<Scalar> cfg;
  cfg.estimator = estimator_config_as<Scalar>(v.estimator);
  cfg.estimator.prior_mode = mode;
  cfg.output_lag = transmit_lag;
  apply_file_model_band(v, &cfg.monitor);
  cfg.cycle_us = static_cast<std::int64_t>(std::llround(v.estimator.sample_period_s * 1e6));
  return cfg;
}

template <typename Scalar, std::size_t M, typename Estimator, typename ForEachFrame>
EcuRunResult run_typed(const VehicleFile& v, ForEachFrame for_each_frame, std::size_t frames_hint,
                       std::size_t lag, std::size_t transmit_lag, core::PriorMode mode,
                       const typename Estimator::Options& options) {
  const firmware::EcuConfig<Scalar> cfg = ecu_config<Scalar>(v, mode, transmit_lag);
  auto app =
      std::make_unique<firmware::EcuApplication<Scalar, M, firmware::NoStepMarkers, Estimator>>();
  if (app->configure(cfg, options) != core::kStatusOk) {
    const core::ParamCheck c = app->estimator().check();
    throw InputError(fmt::format(
        "configuration rejected by the ECU application{}{}{} (check the vehicle file and "
        "--lag)",
        c.ok() ? "" : ": ", c.ok() ? "" : c.bad_field, c.ok() ? "" : std::string(" ") + c.reason));
  }
  EcuRunResult res;
  res.rows.reserve(frames_hint / 3);
  auto record = [&](const firmware::EcuStep<Scalar>& step, const hal::CanFrame& out,
                    std::int64_t t_us) {
    canlog::LogFrame lf;
    lf.interface_name = "can0";
    lf.timed.timestamp_us = t_us;
    lf.timed.frame = out;
    res.output_frames.push_back(lf);
    EcuRow row;
    row.t_s = static_cast<double>(t_us) * 1e-6;
    row.stale_mask = step.input.stale_mask;
    row.estimate_state = static_cast<std::uint8_t>(step.state);
    res.rows.push_back(row);
    core::Sample<double> in;
    in.speed_mps = static_cast<double>(step.input.sample.speed_mps);
    in.steering_angle_rad = static_cast<double>(step.input.sample.steering_angle_rad);
    in.lateral_accel_mps2 = static_cast<double>(step.input.sample.lateral_accel_mps2);
    in.yaw_rate_radps = static_cast<double>(step.input.sample.yaw_rate_radps);
    res.samples.push_back(in);
    const std::size_t n = res.rows.size() - 1;
    auto fill = [&](std::size_t idx, const core::Estimate<Scalar>& e) {
      res.rows[idx].estimate.beta_rad = static_cast<double>(e.state.beta_rad);
      res.rows[idx].estimate.yaw_rate_radps = static_cast<double>(e.state.yaw_rate_radps);
      res.rows[idx].estimate.beta_sigma_rad = static_cast<double>(e.beta_sigma_rad);
      res.rows[idx].estimate.status = step.smoother.status;
    };
    if (step.smoother.window_samples == 0) {
      fill(n, step.smoother.newest);
      return;
    }
    const std::size_t deepest = std::min(lag, step.smoother.window_samples - 1);
    for (std::size_t l = 0; l <= deepest && l <= n; ++l) {
      core::Estimate<Scalar> e;
      if (app->estimator().estimate_at_lag(l, &e)) fill(n - l, e);
    }
  };
  for_each_frame([&](const hal::TimedCanFrame& f) {
    hal::CanFrame out;
    firmware::EcuStep<Scalar> step;
    const std::int64_t t = f.timestamp_us;
    while (app->on_timer(t, &out, &step)) record(step, out, step.input.time_us);
    if (app->on_frame(f.frame, t, &out, &step)) record(step, out, step.input.time_us);
  });
  res.counters = app->counters();
  return res;
}

}  // namespace

namespace {

// The lag the CSV rows are written at, after checking the options against the build.
std::size_t checked_lag(const EcuRunOptions& o, std::size_t transmit_lag) {
  // The firmware is built for one window length; the offline run is that build.
  if (o.window != kEcuWindow) {
    throw InputError(
        fmt::format("option --window: the ECU application is built with window {}, "
                    "not {}",
                    kEcuWindow, o.window));
  }
  if (o.blend) {
    // The blend has no window to look back into (firmware/ecu_estimator.hpp).
    const std::size_t lag = o.lag.value_or(0);
    if (lag != 0 || transmit_lag != 0) {
      throw InputError("option --lag / --transmit-lag: the blend runs at lag 0 only");
    }
    return lag;
  }
  const std::size_t lag = o.lag.value_or(o.window - 1);
  if (lag >= o.window) {
    throw InputError(
        fmt::format("option --lag: {} must be below the window length {}", lag, o.window));
  }
  if (transmit_lag >= o.window) {
    throw InputError(fmt::format("option --transmit-lag: {} must be below the window length {}",
                                 transmit_lag, o.window));
  }
  return lag;
}

// The ECU's estimators on the host: the fixed-lag smoother, or the blend as the blend image
// builds it (firmware/baremetal/ecu_blend.hpp's parameters: window 5, 8 iterations at most,
// monitor rings of 100 cells).
template <typename Scalar>
using HostEcuBlend =
    firmware::BlendEcuEstimator<Scalar, kEcuWindow, 8, core::kLinearMonitorCapacity>;

template <typename Scalar, typename ForEachFrame>
EcuRunResult run_scalar(const VehicleFile& v, ForEachFrame for_each_frame, std::size_t frames_hint,
                        const EcuRunOptions& o, std::size_t lag, std::size_t transmit_lag) {
  if (o.blend) {
    return run_typed<Scalar, kEcuWindow, HostEcuBlend<Scalar>>(
        v, for_each_frame, frames_hint, lag, transmit_lag, o.prior_mode,
        blend_options_for<Scalar>(v, *o.blend));
  }
  return run_typed<Scalar, kEcuWindow, firmware::FixedLagEcuEstimator<Scalar, kEcuWindow>>(
      v, for_each_frame, frames_hint, lag, transmit_lag, o.prior_mode, {});
}

template <typename ForEachFrame>
EcuRunResult run_either(const VehicleFile& v, ForEachFrame for_each_frame, std::size_t frames_hint,
                        const EcuRunOptions& o, std::size_t transmit_lag) {
  const std::size_t lag = checked_lag(o, transmit_lag);
  return o.use_float ? run_scalar<float>(v, for_each_frame, frames_hint, o, lag, transmit_lag)
                     : run_scalar<double>(v, for_each_frame, frames_hint, o, lag, transmit_lag);
}

}  // namespace

EcuRunResult run_ecu_offline(const VehicleFile& v, const std::vector<canlog::LogFrame>& frames,
                             const EcuRunOptions& o, std::size_t transmit_lag) {
  const auto each = [&frames](auto&& fn) {
    for (const canlog::LogFrame& f : frames) fn(f.timed);
  };
  return run_either(v, each, frames.size(), o, transmit_lag);
}

EcuRunResult run_ecu_offline(const VehicleFile& v, canlog::LogStream* frames,
                             const EcuRunOptions& o, std::size_t transmit_lag) {
  const auto each = [frames](auto&& fn) {
    while (const std::vector<hal::TimedCanFrame>* batch = frames->next_batch()) {
      for (const hal::TimedCanFrame& f : *batch) fn(f);
    }
  };
  return run_either(v, each, 0, o, transmit_lag);
}

void check_ecu_run(const VehicleFile& v, const EcuRunOptions& o, std::size_t transmit_lag) {
  (void)checked_lag(o, transmit_lag);
  if (!o.blend) return;
  // Configured as run_typed configures it (the estimator's own checks name the field).
  const firmware::EcuConfig<double> cfg = ecu_config<double>(v, o.prior_mode, transmit_lag);
  auto blend = std::make_unique<HostEcuBlend<double>>();
  if (blend->configure(cfg.estimator, cfg.monitor, blend_options_for<double>(v, *o.blend)) !=
      core::kStatusOk) {
    const core::ParamCheck c = blend->check();
    throw InputError(fmt::format("configuration rejected by the ECU application's blend: '{}' {}",
                                 c.ok() ? "?" : c.bad_field, c.ok() ? "" : c.reason));
  }
}

std::vector<long> match_rows_to_dataset(const std::vector<EcuRow>& rows, const Dataset& d) {
  std::vector<long> match(d.size(), -1);
  std::size_t k = 0;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    // Advance to the latest sample not after the step time.
    while (k + 1 < d.size() && d.t_s[k + 1] <= rows[r].t_s + 1e-9) ++k;
    if (d.size() == 0 || d.t_s[k] > rows[r].t_s + 1e-9) continue;
    const double period = k + 1 < d.size() ? d.t_s[k + 1] - d.t_s[k] : 0.01;
    if (rows[r].t_s - d.t_s[k] < period) match[k] = static_cast<long>(r);
  }
  return match;
}

void check_log_times(const Dataset& d, const std::string& dir) {
  for (std::size_t k = 0; k < d.size(); ++k) {
    // A log's timestamps are microseconds from 0; beyond 1e9 s llround would overflow.
    if (!(d.t_s[k] >= 0.0 && d.t_s[k] < 1e9)) {
      throw InputError(
          fmt::format("{}/t.txt:{}: time {:.9g} s is outside [0, 1e9) s: a CAN "
                      "log's timestamps cannot carry it",
                      dir, k + 1, d.t_s[k]));
    }
  }
}

void check_truth_spans_log(const std::vector<EcuRow>& rows, const Dataset& d,
                           const std::string& truth_dir) {
  if (rows.empty() || d.size() == 0) return;  // nothing to score either way
  const double first = d.t_s.front();
  const double last = d.t_s.back();
  const double period = d.size() > 1 ? (last - first) / static_cast<double>(d.size() - 1) : 0.01;
  const double tolerance = 10.0 * period;
  if (std::abs(rows.front().t_s - first) > tolerance ||
      std::abs(rows.back().t_s - last) > tolerance) {
    throw InputError(fmt::format(
        "option --truth: {} is not the drive the log came from: its {} samples span t {:.3f} .. "
        "{:.3f} s, the log's {} steps t {:.3f} .. {:.3f} s (allowed: {:.3f} s at either end)",
        truth_dir, d.size(), first, last, rows.size(), rows.front().t_s, rows.back().t_s,
        tolerance));
  }
}

}  // namespace sideslip::host
