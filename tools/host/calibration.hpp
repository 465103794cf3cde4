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
#include <string>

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

}  // namespace sideslip::host
