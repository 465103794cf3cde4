// Runs the core estimators over a whole log on the host and collects one row
// per input sample at a chosen lag.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/vehicle_file.hpp"
#include "sideslip/core/types.hpp"
#include "sideslip/firmware/ecu_estimator.hpp"

namespace sideslip::host {

// kSaturating: the Gauss-Newton fixed-lag smoother with saturating tyres
// (core/nonlinear_smoother.hpp), optionally adapting the cornering stiffness. kBlend: the
// Kalman filter and the saturating smoother (lag 0) averaged (core/model_blend.hpp); it takes
// the saturating settings of SaturatingOptions and the window length.
enum class EstimatorKind { kFixedLag, kKalman, kBatch, kSaturating, kBlend };

// Settings of the saturating-tyre smoother (kSaturating only).
struct SaturatingOptions {
  // Peak force / static axle load, both axles; default the [tyre] table's mu
  // per axle (an error if the vehicle file has none).
  std::optional<double> tyre_mu;
  int gauss_newton_iterations{3};
  bool adapt_stiffness{false};
  double stiffness_walk{1e-4};        // sigma of the stiffness-scale random walk per sample
  double stiffness_initial{0.1};      // sigma of the prior on the scales (mean 1)
  double lateral_accel_gain{1.0};     // accelerometer reading / true a_y (body roll)
  double force_error_fraction{0.0};   // model mismatch k1: sigma grows with |a_y| (core docs)
  double force_error_quadratic{0.0};  // model mismatch k2: sigma grows with a_y^2 / g
};

struct RunOptions {
  EstimatorKind kind{EstimatorKind::kFixedLag};
  core::PriorMode prior_mode{core::PriorMode::kPaper};
  std::size_t window{5};           // fixed-lag window length M (1..20)
  std::optional<std::size_t> lag;  // default M - 1 (the window start)
  bool use_float{false};           // run the float instantiation (as on Cortex-M4F)
  // Fixed-lag only: the 3-state [beta, r, b_ay] smoother with a random-walk
  // lateral-acceleration offset (core/offset_smoother.hpp; always exact
  // marginalisation), with the vehicle file's [ay_offset] settings; offset_walk_mps2
  // overrides that table's offset_walk_mps2 (and implies ay_offset).
  bool ay_offset{false};
  std::optional<double> offset_walk_mps2;
  SaturatingOptions saturating{};
  // fgls ([beta, r]) and kf: the consistency monitor (docs/consistency-monitor.md); for fgls, on,
  // the ECU application's beta, sigma and status bit for bit. false gives the plain estimator:
  // the same beta and r with the model's own sigma and no model_mismatch.
  bool consistency_monitor{true};
  // The monitor's model band (core/consistency_monitor.hpp; unset: the vehicle file's [monitor]
  // table, else the core's defaults), for every estimator that carries the monitor (not
  // --ay-offset).
  std::optional<double> model_sigma_base_rad;
  std::optional<double> model_sigma_rear_slip_fraction;
  // The monitor's sigma_beta floor while mismatched: sigma_beta^2 gets max(floor, fraction |beta|,
  // the gates' excess)^2 (unset: the core's defaults); for choosing those values on training
  // drives (scripts/coverage-band-stats --mismatch-floor).
  std::optional<double> mismatch_sigma_floor_rad;
  std::optional<double> mismatch_sigma_fraction;
  // kBlend: the Kalman filter's weight (unset: the vehicle file's [blend], else
  // core::BlendConfig's default; with_file_settings applies the file's).
  std::optional<double> blend_linear_weight;
  std::optional<double> blend_friction_margin;  // kBlend: the friction gate's margin
  // kBlend: how the weight follows the two models' sigma (0 .. 3; unset: the file's or the
  // core's default).
  std::optional<int> blend_sigma_power;
  // The believed road friction (peak a_y / g): arms the monitor's friction gate
  // (core/consistency_monitor.hpp) of every estimator that carries the monitor; unset: off.
  // kBlend keeps its own friction gate and its components' off.
  std::optional<double> road_mu;
};

constexpr std::size_t kMaxWindow = 20;
constexpr std::size_t kMaxSaturatingWindow = 10;  // the window's capacity (its fixed arrays)

struct EstimateRow {
  double beta_rad{0};
  double yaw_rate_radps{0};
  double beta_sigma_rad{0};
  std::uint32_t status{0};
};

// Throws InputError naming the option when the options do not go together (run_estimator's
// checks, for a caller that runs an estimator another way: estimate --log --estimator blend).
void check_run_options(const RunOptions& opt);

// Throws InputError when a blend option (--blend-linear-weight, --blend-sigma-power,
// --blend-friction-margin) is given to another estimator: check_run_options's and
// `estimate --log`'s one refusal.
void check_blend_options_only_with_blend(bool any_blend_option, bool blend);

// Row k holds the estimate of sample k at lag min(lag, lags reached): rows at
// the end of the log that never reach the lag keep their latest estimate.
// Throws InputError for an invalid option (window, lag) or configuration.
std::vector<EstimateRow> run_estimator(const VehicleFile& vehicle,
                                       const std::vector<core::Sample<double>>& samples,
                                       const RunOptions& options);

// The options with what the vehicle file states where the options leave it unset: the
// [monitor] band (for an estimator with the monitor) and the [blend] weight (for the blend).
// run_estimator applies it; a caller that prints describe() applies it first, so the summary
// names the values that run.
RunOptions with_file_settings(const VehicleFile& vehicle, const RunOptions& options);

std::string describe(const RunOptions& options);

// The blend's configurations from a vehicle file and the run's options, as run_estimator's
// kBlend takes them ([kalman] for the Kalman filter, the saturating settings with the tyre mu of
// [tyre] or --tyre-mu, the blend weight and margin, the monitor options on both components'
// monitors, the window): for run_estimator and for the ECU application's blend
// (run_ecu_offline, sideslip-ecu). Throws InputError without a tyre mu.
template <typename Scalar>
firmware::BlendEcuOptions<Scalar> blend_options_for(const VehicleFile& vehicle,
                                                    const RunOptions& opt);

}  // namespace sideslip::host
