// Calls into tools/host/ for the Python module; see facade.hpp. Host errors
// (InputError, candump parse errors) leave as facade::InputError with the
// host's message unchanged, so Python sees the CLI's FILE:LINE: key text.
#include "facade.hpp"

#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "canlog/vector_log.hpp"
#include "host/calibration.hpp"
#include "host/can_drive.hpp"
#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/input_map.hpp"
#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/core/sideslip.hpp"
#include "sideslip/core/status.hpp"

namespace sideslip::facade {

namespace {

// Runs f, turning the host's input errors into facade::InputError.
template <typename F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const host::Refusal& e) {
    throw CalibrationRefused(e.what());
  } catch (const host::InputError& e) {
    throw InputError(e.what());
  } catch (const canlog::CandumpParseError& e) {
    throw InputError(e.what());
  } catch (const canlog::LogParseError& e) {
    throw InputError(e.what());
  }
}

host::Dataset to_dataset(const Inputs& in) {
  host::Dataset d;
  d.t_s = in.t_s;
  d.speed_mps = in.speed_mps;
  d.steering_angle_rad = in.steering_angle_rad;
  d.lateral_accel_mps2 = in.lateral_accel_mps2;
  d.yaw_rate_radps = in.yaw_rate_radps;
  d.beta_true_rad = in.beta_true_rad;
  const std::size_t n = d.t_s.size();
  if (d.speed_mps.size() != n || d.steering_angle_rad.size() != n ||
      d.lateral_accel_mps2.size() != n || d.yaw_rate_radps.size() != n ||
      (!d.beta_true_rad.empty() && d.beta_true_rad.size() != n)) {
    throw InputError(fmt::format(
        "inputs: channels differ in length (t {}, speed {}, steering {}, lateral_accel {}, "
        "yaw_rate {}, beta_true {})",
        n, d.speed_mps.size(), d.steering_angle_rad.size(), d.lateral_accel_mps2.size(),
        d.yaw_rate_radps.size(), d.beta_true_rad.size()));
  }
  // As the CLI refuses t.txt with no value or a 'nan': an empty drive returned no rows, and a
  // NaN or infinite sample was estimated through (speed NaN: status 0 at lag 4).
  if (n == 0) throw InputError("inputs: no samples (the CLI's 't.txt:0: file holds no values')");
  const std::pair<const char*, const std::vector<double>*> channels[] = {
      {"t_s", &d.t_s},
      {"speed_mps", &d.speed_mps},
      {"steering_angle_rad", &d.steering_angle_rad},
      {"lateral_accel_mps2", &d.lateral_accel_mps2},
      {"yaw_rate_radps", &d.yaw_rate_radps},
      {"beta_true_rad", &d.beta_true_rad}};
  for (const auto& [name, values] : channels) {
    for (std::size_t k = 0; k < values->size(); ++k) {
      if (!std::isfinite((*values)[k])) {
        throw InputError(
            fmt::format("inputs.{}[{}]: {} is not a finite number", name, k, (*values)[k]));
      }
    }
  }
  return d;
}

Inputs from_dataset(const host::Dataset& d) {
  Inputs in;
  in.t_s = d.t_s;
  in.speed_mps = d.speed_mps;
  in.steering_angle_rad = d.steering_angle_rad;
  in.lateral_accel_mps2 = d.lateral_accel_mps2;
  in.yaw_rate_radps = d.yaw_rate_radps;
  in.beta_true_rad = d.beta_true_rad;
  return in;
}

Rows to_rows(const std::vector<host::EstimateRow>& rows) {
  Rows r;
  r.beta_rad.reserve(rows.size());
  r.yaw_rate_radps.reserve(rows.size());
  r.beta_sigma_rad.reserve(rows.size());
  r.status.reserve(rows.size());
  for (const host::EstimateRow& e : rows) {
    r.beta_rad.push_back(e.beta_rad);
    r.yaw_rate_radps.push_back(e.yaw_rate_radps);
    r.beta_sigma_rad.push_back(e.beta_sigma_rad);
    r.status.push_back(e.status);
  }
  return r;
}

std::vector<host::EstimateRow> from_rows(const Rows& r) {
  std::vector<host::EstimateRow> rows(r.beta_rad.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k].beta_rad = r.beta_rad[k];
    rows[k].yaw_rate_radps = r.yaw_rate_radps[k];
    rows[k].beta_sigma_rad = r.beta_sigma_rad[k];
    rows[k].status = r.status[k];
  }
  return rows;
}

core::PriorMode prior_mode_of(const std::string& s) {
  if (s == "paper") return core::PriorMode::kPaper;
  if (s == "marginal") return core::PriorMode::kMarginal;
  throw InputError(fmt::format("option prior_mode: '{}' is not one of paper, marginal", s));
}

// The option mapping of `sideslip estimate` (tools/sideslip/cmd_estimate.cpp).
host::RunOptions run_options(const host::VehicleFile& v, const EstimateOptions& o) {
  host::RunOptions opt;
  if (o.estimator == "fgls") {
    opt.kind = host::EstimatorKind::kFixedLag;
  } else if (o.estimator == "kf") {
    opt.kind = host::EstimatorKind::kKalman;
  } else if (o.estimator == "batch") {
    opt.kind = host::EstimatorKind::kBatch;
  } else if (o.estimator == "nonlinear" || o.estimator == "adaptive") {
    // As `sideslip estimate`: the vehicle file's [nonlinear] settings, then the overrides.
    opt = host::saturating_run(v, o.estimator == "adaptive", 0, o.window);
    if (o.tyre_mu) opt.saturating.tyre_mu = o.tyre_mu;
    if (o.gauss_newton_iterations)
      opt.saturating.gauss_newton_iterations = *o.gauss_newton_iterations;
  } else {
    throw InputError(fmt::format(
        "option estimator: '{}' is not one of fgls, kf, batch, nonlinear, adaptive", o.estimator));
  }
  // As the CLI (check_saturating_options_used): ignored elsewhere, so refused.
  if (opt.kind != host::EstimatorKind::kSaturating && (o.tyre_mu || o.gauss_newton_iterations)) {
    const bool both = o.tyre_mu && o.gauss_newton_iterations;
    throw InputError(fmt::format(
        "option{} {}: for the saturating-tyre smoother, only with estimator nonlinear or "
        "adaptive (elsewhere ignored)",
        both ? "s" : "",
        both ? "tyre_mu, gauss_newton_iterations"
             : (o.tyre_mu ? "tyre_mu" : "gauss_newton_iterations")));
  }
  opt.prior_mode = prior_mode_of(o.prior_mode);
  opt.window = o.window;
  opt.lag = o.lag;
  opt.use_float = o.use_float;
  opt.offset_walk_mps2 = o.ay_offset_walk_mps2;
  opt.road_mu = o.road_mu;
  return opt;
}

// One window of capacity kMaxWindow serves every length (chosen at configure).
class StreamingImpl final : public Streaming {
 public:
  // monitor: the consistency monitor's settings (the vehicle file's model band).
  StreamingImpl(const core::EstimatorConfig<double>& cfg,
                const core::ConsistencyMonitorConfig<double>& monitor, std::size_t window) {
    typename core::FixedLagSmoother<double, host::kMaxWindow>::Settings settings;
    settings.monitor = monitor;
    if (smoother_.configure(cfg, settings, window) != core::kStatusOk) {
      const core::ParamCheck c = smoother_.check();
      throw InputError(fmt::format("configuration: '{}' {}", c.bad_field ? c.bad_field : "?",
                                   c.reason ? c.reason : "is invalid"));
    }
  }

  StepResult step(double speed_mps, double steering_angle_rad, double lateral_accel_mps2,
                  double yaw_rate_radps) override {
    core::Sample<double> in;
    in.speed_mps = speed_mps;
    in.steering_angle_rad = steering_angle_rad;
    in.lateral_accel_mps2 = lateral_accel_mps2;
    in.yaw_rate_radps = yaw_rate_radps;
    const core::SmootherOutput<double> out = smoother_.step(in);
    last_status_ = out.status;
    window_samples_ = out.window_samples;
    StepResult r;
    if (out.window_samples == 0) {
      r = result_of(out.newest);
    } else {
      core::Estimate<double> e;
      smoother_.estimate_at_lag(0, &e);
      r = result_of(e);
    }
    return r;
  }

  bool at_lag(std::size_t lag, StepResult* out) const override {
    if (window_samples_ == 0 || lag >= window_samples_) return false;
    core::Estimate<double> e;
    if (!smoother_.estimate_at_lag(lag, &e)) return false;
    *out = result_of(e);
    return true;
  }

  std::size_t window() const override { return smoother_.window_length(); }

 private:
  StepResult result_of(const core::Estimate<double>& e) const {
    StepResult r;
    r.beta_rad = e.state.beta_rad;
    r.yaw_rate_radps = e.state.yaw_rate_radps;
    r.beta_sigma_rad = e.beta_sigma_rad;
    r.status = last_status_;
    r.window_samples = window_samples_;
    return r;
  }

  core::FixedLagSmoother<double, host::kMaxWindow> smoother_{};
  core::Status last_status_{core::kStatusNoEstimate};
  std::size_t window_samples_{0};
};

}  // namespace

Vehicle Vehicle::from_file(const std::string& path) {
  return guarded([&] {
    return Vehicle(std::make_shared<const host::VehicleFile>(host::load_vehicle_file(path)));
  });
}

Vehicle Vehicle::from_toml(const std::string& text, const std::string& label) {
  return guarded([&] {
    return Vehicle(
        std::make_shared<const host::VehicleFile>(host::parse_vehicle_toml(text, label)));
  });
}

std::string Vehicle::to_toml() const {
  return host::to_toml(*file_);
}

std::string Vehicle::name() const {
  return file_->name;
}

double Vehicle::sample_period_s() const {
  return file_->estimator.sample_period_s;
}

Inputs load_dataset(const std::string& dir) {
  return guarded([&] { return from_dataset(host::load_dataset(dir)); });
}

void write_dataset(const std::string& dir, const Inputs& in) {
  guarded([&] {
    const host::Dataset d = to_dataset(in);
    // A folder's beta_true.txt left beside a drive without one would pair its inputs with
    // another drive's reference when read back.
    std::error_code ec;
    if (!d.has_beta_true() &&
        std::filesystem::exists(std::filesystem::path(dir) / "beta_true.txt", ec)) {
      throw InputError(fmt::format(
          "{}/beta_true.txt: another drive's reference would stay beside these inputs (give "
          "beta_true, or remove the file): nothing written",
          dir));
    }
    host::write_dataset(dir, d);
  });
}

Rows estimate(const Vehicle& v, const Inputs& in, const EstimateOptions& o) {
  return guarded([&] {
    const host::Dataset d = to_dataset(in);
    // As the CLI's check_sample_period: the estimators step by the file's period, so a gap in
    // the times would be read as contiguous samples.
    host::check_time_steps(d.t_s, v.sample_period_s(), "inputs.t_s");
    const host::RunOptions opt = run_options(v.file(), o);
    // The saturating smoother runs with [nonlinear]'s factor noise, as in the CLI.
    if (opt.kind == host::EstimatorKind::kSaturating) {
      return to_rows(
          host::run_estimator(host::saturating_vehicle(v.file()), d.samples<double>(), opt));
    }
    return to_rows(host::run_estimator(v.file(), d.samples<double>(), opt));
  });
}

LogRun run_log(const Vehicle& v, const std::string& log_path, const std::string& dbc_path,
               const std::optional<std::string>& inputs_path, const EstimateOptions& o) {
  return guarded([&] {
    // As `sideslip estimate --log [--inputs]`: the car's own layout through the input map,
    // else this build's dbc/sideslip.dbc.
    std::optional<host::InputMap> map;
    if (inputs_path) {
      map = host::load_input_map(*inputs_path, dbc_path);
    } else {
      host::check_dbc_matches_build(dbc_path);
    }
    // As `sideslip estimate --log`: candump, ASC or BLF, chosen by content.
    canlog::LogFormat format = canlog::LogFormat::kUnknown;
    canlog::ReadResult in;
    try {
      in = canlog::read_log(log_path, &format);
    } catch (const canlog::CandumpParseError&) {
      throw;
    } catch (const canlog::LogParseError&) {
      throw;
    } catch (const std::runtime_error& e) {  // the file itself (missing, unreadable)
      throw InputError(e.what());
    }
    host::EcuRunOptions eo;
    eo.prior_mode = prior_mode_of(o.prior_mode);
    eo.window = o.window;
    eo.lag = o.lag;
    eo.use_float = o.use_float;
    host::EcuRunResult r = map ? host::run_ecu_on_car_bus(*map, in.frames, v.file(), eo, 0)
                               : host::run_ecu_offline(v.file(), in.frames, eo, 0);
    if (o.estimator == "nonlinear" || o.estimator == "adaptive") {
      throw InputError("option --estimator: " + o.estimator +
                       " runs from --dataset only (the ECU application runs fgls)");
    }
    if (o.estimator != "fgls") {
      // As the CLI: kf and batch run on the samples the ECU assembled.
      host::RunOptions ro = run_options(v.file(), o);
      ro.prior_mode = core::PriorMode::kPaper;
      const auto est = host::run_estimator(v.file(), r.samples, ro);
      for (std::size_t k = 0; k < est.size(); ++k) r.rows[k].estimate = est[k];
    }
    LogRun out;
    out.frames = in.frames.size();
    out.format = canlog::log_format_name(format);
    const std::size_t n = r.rows.size();
    std::vector<host::EstimateRow> rows(n);
    out.inputs.t_s.resize(n);
    out.stale_mask.resize(n);
    out.estimate_state.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      out.inputs.t_s[k] = r.rows[k].t_s;
      rows[k] = r.rows[k].estimate;
      out.stale_mask[k] = r.rows[k].stale_mask;
      out.estimate_state[k] = r.rows[k].estimate_state;
      out.inputs.speed_mps.push_back(r.samples[k].speed_mps);
      out.inputs.steering_angle_rad.push_back(r.samples[k].steering_angle_rad);
      out.inputs.lateral_accel_mps2.push_back(r.samples[k].lateral_accel_mps2);
      out.inputs.yaw_rate_radps.push_back(r.samples[k].yaw_rate_radps);
    }
    out.rows = to_rows(rows);
    const firmware::EcuCounters& c = r.counters;
    out.counters = {{"received", c.received},
                    {"accepted", c.accepted},
                    {"ignored_id", c.ignored_id},
                    {"rejected_crc", c.rejected_crc},
                    {"rejected_counter_repeated", c.rejected_counter_repeated},
                    {"rejected_counter_jump", c.rejected_counter_jump},
                    {"rejected_length", c.rejected_length},
                    {"rejected_initializing", c.rejected_initializing},
                    {"rejected_signal", c.rejected_signal},
                    {"e2e_timeouts", c.e2e_timeouts},
                    {"stale_signal_cycles", c.stale_signal_cycles},
                    {"timer_steps", c.timer_steps},
                    {"transmitted", c.transmitted},
                    {"encode_saturated", c.encode_saturated}};
    return out;
  });
}

std::vector<long> match_log_rows(const LogRun& run, const Inputs& dataset) {
  return guarded([&] {
    std::vector<host::EcuRow> rows(run.inputs.t_s.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k].t_s = run.inputs.t_s[k];
    const host::Dataset truth = to_dataset(dataset);
    // The match walks both in time order: a shuffled reference matched 10 of 801 rows and left
    // the rest as "no estimate" without a word.
    for (std::size_t k = 1; k < truth.size(); ++k) {
      if (!(truth.t_s[k] > truth.t_s[k - 1])) {
        throw InputError(fmt::format(
            "truth.t_s[{}]: {} s is not after the previous sample's {} s (the reference must be "
            "in time order)",
            k, truth.t_s[k], truth.t_s[k - 1]));
      }
    }
    return host::match_rows_to_dataset(rows, truth);
  });
}

std::string format_csv(const std::vector<double>& t_s, const Rows& rows,
                       const std::vector<double>& beta_true_rad) {
  if (t_s.size() != rows.beta_rad.size() ||
      (!beta_true_rad.empty() && beta_true_rad.size() != t_s.size())) {
    throw InputError("format_csv: t, rows and beta_true differ in length");
  }
  return host::format_estimate_csv(t_s, from_rows(rows), beta_true_rad);
}

CalibrateResult calibrate(const Vehicle& vehicle, const Inputs& in, const CalibrateOptions& o) {
  return guarded([&] {
    const host::Dataset d = to_dataset(in);
    host::check_time_steps(d.t_s, vehicle.sample_period_s(), "inputs.t_s");
    // As sideslip calibrate: keep_stiffness leaves the noise fit only.
    if (o.keep_stiffness && (o.fit_inertia || o.fit_offsets || o.max_rear_stiffness_raise)) {
      throw InputError(
          "calibrate: fit_inertia / fit_offsets / max_rear_stiffness_raise belong to the "
          "stiffness fit, which keep_stiffness skips");
    }
    if (o.keep_stiffness && !o.fit_noise) {
      throw InputError(
          "calibrate: keep_stiffness leaves nothing to fit (add fit_noise; the vehicle would be "
          "the start values)");
    }
    // As --mu: NaN, inf or 100 switched the linear-range (saturation) check off.
    if (!(std::isfinite(o.road_mu) && o.road_mu >= 0.1 && o.road_mu <= 2.0)) {
      throw InputError(fmt::format("calibrate: road_mu {} is outside [0.1, 2]", o.road_mu));
    }
    host::CalibrationOptions co;
    co.fit_stiffness = !o.keep_stiffness;
    co.fit_inertia = o.fit_inertia;
    co.fit_offsets = o.fit_offsets;
    co.fit_noise = o.fit_noise;
    co.rows = host::calibration_rows(d.size(), o.fit_fraction, o.fit_rows);
    co.validation_fraction = o.validation_fraction;
    co.road_mu = o.road_mu;
    if (o.max_rear_stiffness_raise)
      co.limits.max_rear_stiffness_raise = *o.max_rear_stiffness_raise;
    const host::CalibrationResult r = host::calibrate(vehicle.file(), d, co);
    // The CLI's message (tools/sideslip/cmd_calibrate.cpp).
    if (r.refused) throw host::Refusal(fmt::format("calibrate: {} (nothing written)", r.reason));
    std::vector<std::pair<std::string, double>> report;
    for (const host::FittedValue& f : r.values) {
      report.emplace_back(f.name, f.value);
      report.emplace_back(f.name + "_start", f.start);
      report.emplace_back(f.name + "_std_error", f.std_error);
    }
    report.emplace_back("fisher_condition", r.fisher_condition);
    report.emplace_back("heldout_yaw_rate_rms_start_radps", r.heldout_yaw_rms_start);
    report.emplace_back("heldout_yaw_rate_rms_fit_radps", r.heldout_yaw_rms_fit);
    report.emplace_back("heldout_lateral_accel_rms_start_mps2", r.heldout_ay_rms_start);
    report.emplace_back("heldout_lateral_accel_rms_fit_mps2", r.heldout_ay_rms_fit);
    report.emplace_back("heldout_nll_start", r.heldout_nll_start);
    report.emplace_back("heldout_nll_fit", r.heldout_nll_fit);
    report.emplace_back("iterations", static_cast<double>(r.iterations));
    report.emplace_back("fit_end", static_cast<double>(r.fit_end));
    host::VehicleFile v = r.vehicle;
    v.name += o.keep_stiffness ? " (noise calibrated)" : " (calibrated)";
    // Through TOML, as the CLI's output file is what the next run reads.
    Vehicle out = Vehicle::from_toml(host::to_toml(v), "<calibrated>");
    return CalibrateResult{out, co.rows, report};
  });
}

std::vector<std::pair<std::string, std::uint32_t>> status_bits() {
  return {{"low_speed", core::kStatusLowSpeed},
          {"speed_rejected", core::kStatusSpeedRejected},
          {"steering_rejected", core::kStatusSteeringRejected},
          {"yaw_rate_rejected", core::kStatusYawRateRejected},
          {"lateral_accel_rejected", core::kStatusLateralAccelRejected},
          {"not_positive_definite", core::kStatusNotPositiveDefinite},
          {"restarted", core::kStatusRestarted},
          {"warming_up", core::kStatusWarmingUp},
          {"no_estimate", core::kStatusNoEstimate},
          {"invalid_config", core::kStatusInvalidConfig},
          {"capacity_exceeded", core::kStatusCapacityExceeded},
          {"model_mismatch", core::kStatusModelMismatch},
          {"diverged", core::kStatusDiverged}};
}

std::uint32_t status_invalid_mask() {
  return core::kStatusInvalidMask;
}

std::unique_ptr<Streaming> make_streaming(const Vehicle& v, std::size_t window,
                                          const std::string& prior_mode) {
  return guarded([&] {
    if (window < 1 || window > host::kMaxWindow) {
      throw InputError(
          fmt::format("option --window: {} is outside 1..{}", window, host::kMaxWindow));
    }
    core::EstimatorConfig<double> cfg = v.file().estimator;
    cfg.prior_mode = prior_mode_of(prior_mode);
    core::ConsistencyMonitorConfig<double> monitor;
    host::apply_file_model_band(v.file(), &monitor);
    return std::unique_ptr<Streaming>(std::make_unique<StreamingImpl>(cfg, monitor, window));
  });
}

}  // namespace sideslip::facade
