// Identification from a drive WITHOUT the sideslip reference (`sideslip
// calibrate`, docs/cli.md "sideslip calibrate"):
//  - cornering stiffness Cf, Cr by output error: the discrete linear
//    single-track model (the estimator's own, bicycle_model.hpp) is simulated
//    from the measured speed and steering angle, and Cf, Cr minimise the
//    yaw-rate and lateral-acceleration residuals against the measurements.
//    The two channels are weighted by their own residual variance, i.e. the
//    concentrated Gaussian likelihood  N/2 (log SSE_r + log SSE_ay); solved by
//    Levenberg-Marquardt in log(C) with Jacobians by central differences.
//  - factor noise by maximum likelihood of the innovations of the equivalent
//    Kalman filter (Q = diag(sigma_beta^2, sigma_r^2), R = diag(sigma_yaw^2,
//    sigma_ay^2); `marginal` lag 0 is that filter), Nelder-Mead in log sigma.
// Both use rows [begin, end) only (the tuning protocol: first half).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"

namespace sideslip::host {

struct StiffnessFit {
  double cf_npr{0};
  double cr_npr{0};
  double yaw_rate_rms_radps{0};      // output-error residual RMS at the optimum
  double lateral_accel_rms_mps2{0};  // output-error residual RMS at the optimum
  double initial_yaw_rate_rms_radps{0};
  double initial_lateral_accel_rms_mps2{0};
  double steering_offset_rad{0};  // fitted only with fit_offsets
  double yaw_rate_offset_radps{0};
  double lateral_accel_offset_mps2{0};
  double yaw_inertia_kgm2{0};  // fitted only with fit_inertia
  int iterations{0};
  bool converged{false};
};

// Output-error RMS of both channels for given stiffness (no fitting).
void output_error_rms(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                      double cf, double cr, double* yaw_rms, double* ay_rms);

StiffnessFit fit_cornering_stiffness(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                     std::size_t end, bool fit_offsets, bool fit_inertia);

struct NoiseFit {
  core::FactorNoise<double> noise{};
  double neg_log_likelihood{0};
  double initial_neg_log_likelihood{0};
  int evaluations{0};
};

// Negative log-likelihood (per sample, constants dropped) of the innovations.
double innovation_nll(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                      const core::FactorNoise<double>& n);

NoiseFit fit_factor_noise(const VehicleFile& v, const Dataset& d, std::size_t begin,
                          std::size_t end);

// ---------------------------------------------------------------------------
// Safe calibration (`sideslip calibrate`, docs/calibration.md). The functions
// above are the unregularised fits (kept: they made the shipped Stanford
// files); calibrate() wraps them with physical bounds, a prior towards the
// start values, standard errors, an informativeness measure, a held-out
// validation and refusals.

// Physical bounds and the prior (documented in docs/calibration.md).
struct CalibrationPrior {
  // Prior sigma of log C_f, log C_r. A user's value is off by up to +-30 %, but the fit's own
  // error is larger than its SE says (the linear model absorbs roll, load transfer and offsets
  // into C), so the prior is weighted harder than that belief: 0.1, chosen on the zoo's
  // training seeds among 0.3, 0.2, 0.15, 0.1 (docs/zoo.md, "Choices made on the training seeds").
  double log_stiffness_sigma{0.1};
  double log_inertia_sigma{0.2};    // prior sigma of log J_z: +-20 %
  double stiffness_min_ratio{0.3};  // C within [0.3, 3] x the start value
  double stiffness_max_ratio{3.0};
  double dynamic_index_min{0.6};  // J_z / (m lf lr) within [0.6, 1.5]
  double dynamic_index_max{1.5};
  double steering_offset_sigma_rad{0.01};  // nuisance offsets (--fit-offsets), weak priors
  double yaw_rate_offset_sigma_radps{0.01};
  double lateral_accel_offset_sigma_mps2{0.3};
};

// Documented noise-sigma ranges of --fit-noise (docs/calibration.md): the
// lower ends are what a production ESC sensor cluster plus the single-track
// model's error can honestly claim; a_y >= 0.05 m/s^2 forbids the 1e-5 of
// issue 12 that made the saturating smoother diverge.
struct NoiseBounds {
  double beta_dynamics_rad[2]{1e-5, 0.05};
  double yaw_rate_dynamics_radps[2]{1e-4, 0.1};
  double yaw_rate_meas_radps[2]{5e-4, 0.05};
  double lateral_accel_mps2[2]{0.05, 3.0};
};

// Refusal thresholds: a-priori engineering values, checked on the zoo's
// training seeds only, never tuned on the scored ones (docs/calibration.md).
struct CalibrationLimits {
  double min_fused_duration_s{20.0};  // time above the estimator's min speed
  double min_fast_duration_s{10.0};   // time at >= fast_speed_mps
  double fast_speed_mps{10.0};
  double min_lateral_accel_rms_mps2{0.5};     // "too straight" below
  double linear_range_fraction_of_mu_g{0.6};  // |a_y| above this x mu g ...
  double max_saturated_fraction{0.01};        // ... on more than this fraction of samples
  double max_sideslip_rate_radps{0.1};        // |a_y/u - r| averaged over 0.5 s: spin / slide
  double max_fisher_condition{1e6};           // of the data information (log parameters)
  double max_se_over_prior{0.7};        // posterior SE / prior sigma: the drive taught nothing
  double min_heldout_improvement{0.0};  // relative output-error cost decrease on the tail
  // Fitted C_r / start C_r above this is refused: a stiffer rear axle makes a linear estimator
  // state a smaller |beta| for the same r and a_y. A conservative policy, not a law: raises
  // towards the true C_r help, but overshooting ones harm, and without beta calibration cannot
  // tell them apart (docs/calibration.md, "A stiffer rear axle"). 3.0 (the physical bound,
  // stiffness_max_ratio) is no limit. 1.0 (never raise) was chosen on the zoo's
  // training seeds by a rule declared first (scripts/rear-raise-stats: fewest fgls drives made
  // more than 10 % worse, 190 -> 46 of 931).
  double max_rear_stiffness_raise{1.0};
};

struct CalibrationOptions {
  bool fit_stiffness{true};
  bool fit_inertia{false};
  bool fit_offsets{false};
  bool fit_noise{false};
  std::size_t rows{0};               // use rows [0, rows); 0: the whole drive
  double validation_fraction{0.25};  // of those, the tail held out for validation
  double road_mu{1.0};               // for the linear-range check only
  CalibrationPrior prior{};
  NoiseBounds noise_bounds{};
  CalibrationLimits limits{};
};

struct FittedValue {
  std::string name;  // the vehicle-file key
  double start{0};
  double value{0};
  double std_error{0};  // from the posterior information (Gauss-Newton), same unit
  bool at_bound{false};
};

struct CalibrationResult {
  bool refused{false};
  std::string reason;   // why (refused), one line naming the criterion and the numbers
  VehicleFile vehicle;  // the calibrated file (the start file when refused)
  std::vector<FittedValue> values;
  std::size_t fit_end{0};  // fit rows [0, fit_end), validation [fit_end, rows)
  std::size_t rows{0};
  double fisher_condition{0};
  // Held-out output error (yaw-rate and a_y, no beta), start vs fitted:
  double heldout_yaw_rms_start{0}, heldout_yaw_rms_fit{0};
  double heldout_ay_rms_start{0}, heldout_ay_rms_fit{0};
  double heldout_nll_start{0}, heldout_nll_fit{0};  // --fit-noise: innovation NLL on the tail
  int iterations{0};
};

// Regularised, bounded output-error fit of [log Cf, log Cr, offsets, log J_z]
// on rows [begin, end): returns the fitted values and standard errors.
// Exposed for the tests (standard errors vs a finite-difference Hessian).
struct RegularisedFit {
  StiffnessFit fit;
  std::vector<FittedValue> values;
  double fisher_condition{0};
  // MAP cost (half the sum of squared weighted residuals incl. prior) at the
  // optimum as a function of the free parameters, for the Hessian test.
  std::vector<double> theta;  // free parameters (log C, offsets, log J_z) at the optimum
  double weight_yaw{0};       // channel weights at the optimum (1 / (RMS sqrt(tau)))
  double weight_ay{0};
};
RegularisedFit fit_regularised(const VehicleFile& v, const Dataset& d, std::size_t begin,
                               std::size_t end, const CalibrationOptions& o);
// The MAP cost at free parameters theta (same order as RegularisedFit::theta),
// with the channel weights frozen at the given ones.
double regularised_cost(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                        const CalibrationOptions& o, const std::vector<double>& theta,
                        double weight_yaw, double weight_ay);

// fit_factor_noise within bounds (each sigma in its [min, max]).
NoiseFit fit_factor_noise_bounded(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                  std::size_t end, const NoiseBounds& bounds);

// The rows `sideslip calibrate` uses, [0, result): with fit_fraction 0.5 exactly the first
// half [0, n/2) (the evaluation's first span), else floor(fraction * n); fit_rows overrides.
// Throws InputError naming --fit-fraction / --fit-rows when out of range.
std::size_t calibration_rows(std::size_t drive_rows, double fit_fraction,
                             const std::optional<std::size_t>& fit_rows);

CalibrationResult calibrate(const VehicleFile& start, const Dataset& d,
                            const CalibrationOptions& o);

}  // namespace sideslip::host
