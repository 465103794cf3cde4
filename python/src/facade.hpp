// The one place the Python module meets the host library (tools/host/): plain
// vectors and strings in, plain vectors out. When the host API changes, only
// facade.cpp changes; module.cpp binds these declarations and nothing else.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace sideslip::host {
struct VehicleFile;
}

namespace sideslip::facade {

// Bad input (a file, a key, an option): the message is the host's "FILE:LINE: what".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `sideslip calibrate` refused the drive (exit 1 in the CLI): the reason, nothing fitted.
class CalibrationRefused : public InputError {
 public:
  using InputError::InputError;
};

// A vehicle file, parsed and validated (immutable once made).
class Vehicle {
 public:
  static Vehicle from_file(const std::string& path);
  static Vehicle from_toml(const std::string& text, const std::string& label);
  std::string to_toml() const;
  std::string name() const;
  double sample_period_s() const;
  const host::VehicleFile& file() const { return *file_; }

 private:
  explicit Vehicle(std::shared_ptr<const host::VehicleFile> f) : file_(std::move(f)) {}
  std::shared_ptr<const host::VehicleFile> file_;
};

// Input channels of a drive, one value per sample (SI units, road-wheel steering).
struct Inputs {
  std::vector<double> t_s;
  std::vector<double> speed_mps;
  std::vector<double> steering_angle_rad;
  std::vector<double> lateral_accel_mps2;
  std::vector<double> yaw_rate_radps;
  std::vector<double> beta_true_rad;  // empty: no reference
};

// Stanford text layout (t.txt, vx.txt, ...): the CLI's reader and writer.
Inputs load_dataset(const std::string& dir);
void write_dataset(const std::string& dir, const Inputs& in);

struct EstimateOptions {
  std::string estimator{"fgls"};  // fgls | kf | batch | nonlinear | adaptive
  std::size_t window{5};
  std::optional<std::size_t> lag;
  std::string prior_mode{"paper"};  // paper | marginal
  bool use_float{false};
  std::optional<double> ay_offset_walk_mps2;  // fgls: 3-state offset smoother
  // nonlinear/adaptive: override the vehicle file's [nonlinear] settings when set.
  std::optional<double> tyre_mu;
  std::optional<int> gauss_newton_iterations;
  // The believed road friction: arms the consistency monitor's friction gate (--road-mu).
  std::optional<double> road_mu;
};

struct Rows {
  std::vector<double> beta_rad;
  std::vector<double> yaw_rate_radps;
  std::vector<double> beta_sigma_rad;
  std::vector<std::uint32_t> status;
};

// `sideslip estimate --dataset`: one row per sample.
Rows estimate(const Vehicle& v, const Inputs& in, const EstimateOptions& o);

// One candump log run through the ECU application (`sideslip estimate --log`).
struct LogRun {
  Inputs inputs;  // per step: step time and the assembled input (NaN = stale)
  Rows rows;      // per step, at the CSV lag
  std::vector<std::uint8_t> stale_mask;
  std::vector<std::uint8_t> estimate_state;
  std::size_t frames{0};
  std::string format;  // candump | asc | blf (by content, as the CLI)
  std::vector<std::pair<std::string, std::uint64_t>> counters;  // the ECU's frame counters
};

// inputs_path: an input map (docs/input-map.md) onto the car's own DBC `dbc_path`; without it
// the log must carry this build's dbc/sideslip.dbc.
LogRun run_log(const Vehicle& v, const std::string& log_path, const std::string& dbc_path,
               const std::optional<std::string>& inputs_path, const EstimateOptions& o);

// Per dataset row, the index of the log step it matches (or -1); as `--truth`.
std::vector<long> match_log_rows(const LogRun& run, const Inputs& dataset);

// `sideslip estimate` CSV text (t_s,beta_rad,...[,beta_true_rad]).
std::string format_csv(const std::vector<double>& t_s, const Rows& rows,
                       const std::vector<double>& beta_true_rad);

struct CalibrateOptions {
  double fit_fraction{0.5};
  std::optional<std::size_t> fit_rows;
  bool fit_noise{false};
  bool keep_stiffness{false};
  bool fit_offsets{false};
  bool fit_inertia{false};
  double validation_fraction{0.25};  // tail of the used rows held out for validation
  double road_mu{1.0};               // for the linear-range check
  // Refuse a fitted C_r above this x the start value (1..3); unset: calibrate's default
  // (host::CalibrationLimits).
  std::optional<double> max_rear_stiffness_raise;
};

struct CalibrateResult {
  Vehicle vehicle;
  std::size_t rows_used{0};
  // Per fitted key: value, start, std_error; and the fit's diagnostics (fisher_condition,
  // held-out errors, iterations, fit_end).
  std::vector<std::pair<std::string, double>> report;
};

// `sideslip calibrate`: the same safe fit (host::calibrate), the same vehicle TOML; throws
// CalibrationRefused with the CLI's reason when the drive cannot support the fit.
CalibrateResult calibrate(const Vehicle& v, const Inputs& in, const CalibrateOptions& o);

// Status bits (core/status.hpp) by name, and the "must not be used" mask.
std::vector<std::pair<std::string, std::uint32_t>> status_bits();
std::uint32_t status_invalid_mask();

struct StepResult {
  double beta_rad{0};
  double yaw_rate_radps{0};
  double beta_sigma_rad{0};
  std::uint32_t status{0};
  std::size_t window_samples{0};
};

// Streaming fixed-lag smoother (fgls) of window 1..20, one sample per step().
class Streaming {
 public:
  virtual ~Streaming() = default;
  // Lag-0 estimate of the sample just given (what `estimate(..., lag=0)` reports).
  virtual StepResult step(double speed_mps, double steering_angle_rad, double lateral_accel_mps2,
                          double yaw_rate_radps) = 0;
  // Estimate of the sample `lag` steps back; false when the window is shorter.
  virtual bool at_lag(std::size_t lag, StepResult* out) const = 0;
  virtual std::size_t window() const = 0;
};

std::unique_ptr<Streaming> make_streaming(const Vehicle& v, std::size_t window,
                                          const std::string& prior_mode);

}  // namespace sideslip::facade
