#include "host/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "sideslip/core/bicycle_model.hpp"

namespace sideslip::host {

namespace {

struct Sse {
  double yaw{0};
  double ay{0};
  std::size_t n{0};
};

// Free run of the estimator's discrete model with parameters p from the measured u and
// delta - steering_offset_rad. Below min_speed the model is not valid: the state restarts from
// [0, r_meas]. Calls visit(k, predicted yaw rate, predicted a_y) for every sample it runs on.
template <typename Visit>
void free_run(const VehicleFile& v, const core::VehicleParams<double>& p, const Dataset& d,
              std::size_t begin, std::size_t end, double steering_offset_rad, Visit visit) {
  const auto c = core::ModelConstants<double>::make(p, v.estimator.sample_period_s);
  const double vmin = v.estimator.limits.min_speed_mps;
  core::Vec2<double> x;
  bool running = false;
  for (std::size_t k = begin; k < end; ++k) {
    const double u = d.speed_mps[k];
    if (!(u >= vmin)) {
      running = false;
      continue;
    }
    if (!running) {
      x(0) = 0.0;
      x(1) = d.yaw_rate_radps[k];
      running = true;
    } else {
      const core::Transition<double> t = core::discrete_transition(c, d.speed_mps[k - 1]);
      x = core::predict_state(t, x, d.steering_angle_rad[k - 1] - steering_offset_rad);
    }
    const core::RowVec2<double> h = core::lateral_accel_row(c, u);
    const double ay = h(0) * x(0) + h(1) * x(1) +
                      c.front_stiffness_over_mass * (d.steering_angle_rad[k] - steering_offset_rad);
    visit(k, x(1), ay);
  }
}

// Output error of the free run with stiffness cf, cr (no offsets: delta - 0.0 is delta).
Sse simulate_output_error(const VehicleFile& v, const Dataset& d, std::size_t begin,
                          std::size_t end, double cf, double cr) {
  core::VehicleParams<double> p = v.estimator.vehicle;
  p.cornering_stiffness_front_npr = cf;
  p.cornering_stiffness_rear_npr = cr;
  Sse s;
  free_run(v, p, d, begin, end, 0.0, [&](std::size_t k, double r, double ay) {
    const double ey = d.yaw_rate_radps[k] - r;
    const double ea = d.lateral_accel_mps2[k] - ay;
    s.yaw += ey * ey;
    s.ay += ea * ea;
    ++s.n;
  });
  return s;
}

// Residual vector for LM, weighted by the channel sigmas.
void residuals(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
               const double* th, double w_yaw, double w_ay, std::vector<double>* out) {
  const double d_off = th[2];
  const double r_off = th[3];
  const double ay_off = th[4];
  core::VehicleParams<double> p = v.estimator.vehicle;
  p.yaw_inertia_kgm2 *= std::exp(th[5]);
  p.cornering_stiffness_front_npr = std::exp(th[0]);
  p.cornering_stiffness_rear_npr = std::exp(th[1]);
  out->clear();
  free_run(v, p, d, begin, end, d_off, [&](std::size_t k, double r, double ay) {
    out->push_back(w_yaw * (d.yaw_rate_radps[k] - r_off - r));
    out->push_back(w_ay * (d.lateral_accel_mps2[k] - ay_off - ay));
  });
}

}  // namespace

void output_error_rms(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                      double cf, double cr, double* yaw_rms, double* ay_rms) {
  const Sse s = simulate_output_error(v, d, begin, end, cf, cr);
  const double n = static_cast<double>(std::max<std::size_t>(s.n, 1));
  *yaw_rms = std::sqrt(s.yaw / n);
  *ay_rms = std::sqrt(s.ay / n);
}

double innovation_nll(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                      const core::FactorNoise<double>& n) {
  const auto c =
      core::ModelConstants<double>::make(v.estimator.vehicle, v.estimator.sample_period_s);
  const double vmin = v.estimator.limits.min_speed_mps;
  const double q0 = n.beta_dynamics_rad * n.beta_dynamics_rad;
  const double q1 = n.yaw_rate_dynamics_radps * n.yaw_rate_dynamics_radps;
  const double ry = n.yaw_rate_meas_radps * n.yaw_rate_meas_radps;
  const double ra = n.lateral_accel_mps2 * n.lateral_accel_mps2;
  double x0 = 0, x1 = 0;
  double p00 = 0, p01 = 0, p11 = 0;
  bool running = false;
  double nll = 0;
  std::size_t count = 0;
  std::size_t since_start = 0;
  auto update = [&](double h0, double h1, double z, double r) {
    const double ph0 = p00 * h0 + p01 * h1;
    const double ph1 = p01 * h0 + p11 * h1;
    const double s = h0 * ph0 + h1 * ph1 + r;
    const double innov = z - (h0 * x0 + h1 * x1);
    const double k0 = ph0 / s;
    const double k1 = ph1 / s;
    x0 += k0 * innov;
    x1 += k1 * innov;
    p00 -= k0 * ph0;
    p01 -= k0 * ph1;
    p11 -= k1 * ph1;
    // The first samples after a (re)start are dominated by the vague prior.
    if (since_start > 50) {
      nll += std::log(s) + innov * innov / s;
    }
  };
  for (std::size_t k = begin; k < end; ++k) {
    const double u = d.speed_mps[k];
    if (!(u >= vmin)) {
      running = false;
      continue;
    }
    if (!running) {
      x0 = 0;
      x1 = 0;
      p00 = p11 = 1e4;
      p01 = 0;
      running = true;
      since_start = 0;
    } else {
      const core::Transition<double> t = core::discrete_transition(c, d.speed_mps[k - 1]);
      core::Vec2<double> x;
      x(0) = x0;
      x(1) = x1;
      const core::Vec2<double> next = core::predict_state(t, x, d.steering_angle_rad[k - 1]);
      x0 = next(0);
      x1 = next(1);
      const double a00 = t.f(0, 0) * p00 + t.f(0, 1) * p01;
      const double a01 = t.f(0, 0) * p01 + t.f(0, 1) * p11;
      const double a10 = t.f(1, 0) * p00 + t.f(1, 1) * p01;
      const double a11 = t.f(1, 0) * p01 + t.f(1, 1) * p11;
      p00 = a00 * t.f(0, 0) + a01 * t.f(0, 1) + q0;
      p01 = a10 * t.f(0, 0) + a11 * t.f(0, 1);
      p11 = a10 * t.f(1, 0) + a11 * t.f(1, 1) + q1;
    }
    const core::RowVec2<double> h = core::lateral_accel_row(c, u);
    update(h(0), h(1),
           d.lateral_accel_mps2[k] - c.front_stiffness_over_mass * d.steering_angle_rad[k], ra);
    update(0.0, 1.0, d.yaw_rate_radps[k], ry);
    ++since_start;
    ++count;
  }
  return count > 0 ? 0.5 * nll / static_cast<double>(count) : 0.0;
}

namespace {
using Vec4 = std::array<double, 4>;

// Nelder-Mead in log sigma; inside(th) says whether a point is admissible.
template <typename Inside>
NoiseFit nelder_mead_noise(const VehicleFile& v, const Dataset& d, std::size_t begin,
                           std::size_t end, const Vec4& start, Inside inside) {
  auto to_noise = [&](const Vec4& th) {
    core::FactorNoise<double> n = v.estimator.noise;
    n.beta_dynamics_rad = std::exp(th[0]);
    n.yaw_rate_dynamics_radps = std::exp(th[1]);
    n.yaw_rate_meas_radps = std::exp(th[2]);
    n.lateral_accel_mps2 = std::exp(th[3]);
    return n;
  };
  int evals = 0;
  auto f = [&](const Vec4& th) {
    ++evals;
    if (!inside(th)) return std::numeric_limits<double>::max();
    return innovation_nll(v, d, begin, end, to_noise(th));
  };
  const auto& n0 = v.estimator.noise;
  NoiseFit fit;
  fit.initial_neg_log_likelihood = innovation_nll(v, d, begin, end, n0);
  // Nelder-Mead, deterministic.
  std::array<Vec4, 5> simplex;
  std::array<double, 5> fv;
  simplex[0] = start;
  for (std::size_t i = 0; i < 4; ++i) {
    simplex[i + 1] = start;
    simplex[i + 1][i] += 0.7;
  }
  for (std::size_t i = 0; i < 5; ++i) fv[i] = f(simplex[i]);
  for (int it = 0; it < 600; ++it) {
    std::array<std::size_t, 5> idx{0, 1, 2, 3, 4};
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return fv[a] < fv[b]; });
    std::array<Vec4, 5> s2;
    std::array<double, 5> f2;
    for (std::size_t i = 0; i < 5; ++i) {
      s2[i] = simplex[idx[i]];
      f2[i] = fv[idx[i]];
    }
    simplex = s2;
    fv = f2;
    if (fv[4] - fv[0] < 1e-9) break;
    Vec4 centroid{0, 0, 0, 0};
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t j = 0; j < 4; ++j) centroid[j] += simplex[i][j] / 4.0;
    }
    auto along = [&](double t) {
      Vec4 p;
      for (std::size_t j = 0; j < 4; ++j) p[j] = centroid[j] + t * (simplex[4][j] - centroid[j]);
      return p;
    };
    const Vec4 xr = along(-1.0);
    const double fr = f(xr);
    if (fr < fv[0]) {
      const Vec4 xe = along(-2.0);
      const double fe = f(xe);
      if (fe < fr) {
        simplex[4] = xe;
        fv[4] = fe;
      } else {
        simplex[4] = xr;
        fv[4] = fr;
      }
    } else if (fr < fv[3]) {
      simplex[4] = xr;
      fv[4] = fr;
    } else {
      const Vec4 xc = along(fr < fv[4] ? -0.5 : 0.5);
      const double fc = f(xc);
      if (fc < std::min(fr, fv[4])) {
        simplex[4] = xc;
        fv[4] = fc;
      } else {
        for (std::size_t i = 1; i < 5; ++i) {
          for (std::size_t j = 0; j < 4; ++j) {
            simplex[i][j] = simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j]);
          }
          fv[i] = f(simplex[i]);
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < 5; ++i) {
    if (fv[i] < fv[best]) best = i;
  }
  fit.noise = to_noise(simplex[best]);
  fit.neg_log_likelihood = fv[best];
  fit.evaluations = evals;
  return fit;
}

// Start from the file's sigmas, except a_y: the authors' 7 m/s^2 is a
// weighting choice, not a noise level; start at 0.5 m/s^2.
Vec4 noise_start(const VehicleFile& v) {
  const auto& n0 = v.estimator.noise;
  return {std::log(n0.beta_dynamics_rad), std::log(n0.yaw_rate_dynamics_radps),
          std::log(n0.yaw_rate_meas_radps), std::log(0.5)};
}
}  // namespace

NoiseFit fit_factor_noise(const VehicleFile& v, const Dataset& d, std::size_t begin,
                          std::size_t end) {
  return nelder_mead_noise(v, d, begin, end, noise_start(v), [](const Vec4& th) {
    for (double t : th) {
      if (!(t > -25.0 && t < 5.0)) return false;
    }
    return true;
  });
}

NoiseFit fit_factor_noise_bounded(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                  std::size_t end, const NoiseBounds& b) {
  const std::array<const double*, 4> range = {b.beta_dynamics_rad, b.yaw_rate_dynamics_radps,
                                              b.yaw_rate_meas_radps, b.lateral_accel_mps2};
  Vec4 lo{};
  Vec4 hi{};
  Vec4 start = noise_start(v);
  for (std::size_t i = 0; i < 4; ++i) {
    lo[i] = std::log(range[i][0]);
    hi[i] = std::log(range[i][1]);
    // Keep the initial simplex (start + 0.7 per axis) inside the box.
    start[i] = std::clamp(start[i], lo[i], hi[i] - 0.7);
  }
  return nelder_mead_noise(v, d, begin, end, start, [&](const Vec4& th) {
    for (std::size_t i = 0; i < 4; ++i) {
      if (!(th[i] >= lo[i] && th[i] <= hi[i])) return false;
    }
    return true;
  });
}

}  // namespace sideslip::host

// ---------------------------------------------------------------------------
// Safe calibration.
namespace sideslip::host {

namespace {

constexpr double kSpinWindowS = 0.5;

struct Box {
  std::array<double, 6> lo{};
  std::array<double, 6> hi{};
  std::array<double, 6> prior_mean{};
  std::array<double, 6> prior_sigma{};
};

// theta = [log Cf, log Cr, steering offset, yaw-rate offset, a_y offset, log J_z scale]
Box make_box(const VehicleFile& v, const CalibrationPrior& p) {
  const auto& vp = v.estimator.vehicle;
  Box b;
  const double mlflr = vp.mass_kg * vp.cog_to_front_axle_m * vp.cog_to_rear_axle_m;
  const double c0[2] = {vp.cornering_stiffness_front_npr, vp.cornering_stiffness_rear_npr};
  for (std::size_t i = 0; i < 2; ++i) {
    b.prior_mean[i] = std::log(c0[i]);
    b.prior_sigma[i] = p.log_stiffness_sigma;
    b.lo[i] = std::log(p.stiffness_min_ratio * c0[i]);
    b.hi[i] = std::log(p.stiffness_max_ratio * c0[i]);
  }
  const double inf = std::numeric_limits<double>::infinity();
  b.prior_sigma[2] = p.steering_offset_sigma_rad;
  b.prior_sigma[3] = p.yaw_rate_offset_sigma_radps;
  b.prior_sigma[4] = p.lateral_accel_offset_sigma_mps2;
  for (std::size_t i = 2; i < 5; ++i) {
    b.lo[i] = -inf;
    b.hi[i] = inf;
  }
  b.prior_sigma[5] = p.log_inertia_sigma;
  b.lo[5] = std::log(p.dynamic_index_min * mlflr / vp.yaw_inertia_kgm2);
  b.hi[5] = std::log(p.dynamic_index_max * mlflr / vp.yaw_inertia_kgm2);
  // A start value outside the physical range: the prior mean is its projection.
  b.prior_mean[5] = std::clamp(0.0, b.lo[5], b.hi[5]);
  return b;
}

std::vector<std::size_t> free_parameters(const CalibrationOptions& o) {
  std::vector<std::size_t> f = {0, 1};
  if (o.fit_inertia) f.push_back(5);
  if (o.fit_offsets) {
    f.push_back(2);
    f.push_back(3);
    f.push_back(4);
  }
  return f;
}

// Output-error residuals are strongly autocorrelated (model error, not white
// noise): each channel is weighted by 1 / (RMS sqrt(tau)), tau = (1 + rho) /
// (1 - rho) the AR(1) integrated autocorrelation time, so the data count as
// N / tau independent samples and the prior is not swamped by correlated ones.
void channel_weights(const std::vector<double>& r, bool with_tau, double* wy, double* wa) {
  double s[2] = {0, 0};
  double lag1[2] = {0, 0};
  const std::size_t n = r.size() / 2;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < 2; ++c) {
      const double x = r[2 * i + c];
      s[c] += x * x;
      if (i > 0) lag1[c] += x * r[2 * (i - 1) + c];
    }
  }
  double w[2];
  for (std::size_t c = 0; c < 2; ++c) {
    const double eps = std::numeric_limits<double>::min();
    const double rho = s[c] > eps ? std::clamp(lag1[c] / s[c], 0.0, 0.999) : 0.0;
    const double tau = with_tau ? (1.0 + rho) / (1.0 - rho) : 1.0;
    const double rms = std::sqrt(s[c] / static_cast<double>(std::max<std::size_t>(n, 1)));
    w[c] = 1.0 / std::max(rms * std::sqrt(tau), eps);
  }
  *wy = w[0];
  *wa = w[1];
}

double cost_of(const std::vector<double>& r, const Box& b, const std::vector<std::size_t>& free,
               const std::array<double, 6>& th) {
  double c = 0;
  for (double x : r) c += x * x;
  for (std::size_t j : free) {
    const double z = (th[j] - b.prior_mean[j]) / b.prior_sigma[j];
    c += z * z;
  }
  return 0.5 * c;
}

std::array<double, 6> full_theta(const VehicleFile& v, const Box& b,
                                 const std::vector<std::size_t>& free,
                                 const std::vector<double>& theta) {
  std::array<double, 6> th{};
  th[0] = std::log(v.estimator.vehicle.cornering_stiffness_front_npr);
  th[1] = std::log(v.estimator.vehicle.cornering_stiffness_rear_npr);
  th[5] = b.prior_mean[5];
  for (std::size_t i = 0; i < free.size(); ++i) th[free[i]] = theta[i];
  return th;
}

}  // namespace

double regularised_cost(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                        const CalibrationOptions& o, const std::vector<double>& theta,
                        double weight_yaw, double weight_ay) {
  const Box b = make_box(v, o.prior);
  const std::vector<std::size_t> free = free_parameters(o);
  const std::array<double, 6> th = full_theta(v, b, free, theta);
  std::vector<double> r;
  residuals(v, d, begin, end, th.data(), weight_yaw, weight_ay, &r);
  return cost_of(r, b, free, th);
}

namespace {

// The output-error Levenberg-Marquardt fit. regularised: the safe fit (prior,
// bounds, autocorrelation-aware weights, posterior information); otherwise
// the plain maximum-likelihood fit of fit_cornering_stiffness.
RegularisedFit output_error_fit(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                std::size_t end, const CalibrationOptions& o, bool regularised) {
  Box b = make_box(v, o.prior);
  if (!regularised) {
    const double inf = std::numeric_limits<double>::infinity();
    b.prior_sigma.fill(inf);
    b.lo.fill(-inf);
    b.hi.fill(inf);
    b.prior_mean[5] = 0.0;
  }
  const std::vector<std::size_t> free = free_parameters(o);
  const auto nfree = static_cast<Eigen::Index>(free.size());
  std::array<double, 6> th{};
  th[0] = b.prior_mean[0];
  th[1] = b.prior_mean[1];
  th[5] = b.prior_mean[5];
  const double steps[6] = {1e-4, 1e-4, 1e-5, 1e-5, 1e-3, 1e-4};
  RegularisedFit out;
  StiffnessFit& fit = out.fit;
  output_error_rms(v, d, begin, end, std::exp(th[0]), std::exp(th[1]),
                   &fit.initial_yaw_rate_rms_radps, &fit.initial_lateral_accel_rms_mps2);
  std::vector<double> r;
  std::vector<double> rp;
  std::vector<double> rm;
  double wy = 0;
  double wa = 0;
  double lambda = 1e-3;
  auto jacobian = [&](const std::array<double, 6>& at, Eigen::MatrixXd* jac) {
    jac->resize(static_cast<Eigen::Index>(r.size()), nfree);
    for (Eigen::Index jj = 0; jj < nfree; ++jj) {
      const std::size_t j = free[static_cast<std::size_t>(jj)];
      std::array<double, 6> tp = at;
      std::array<double, 6> tm = at;
      tp[j] += steps[j];
      tm[j] -= steps[j];
      residuals(v, d, begin, end, tp.data(), wy, wa, &rp);
      residuals(v, d, begin, end, tm.data(), wy, wa, &rm);
      for (std::size_t i = 0; i < r.size(); ++i) {
        (*jac)(static_cast<Eigen::Index>(i), jj) = (rp[i] - rm[i]) / (2.0 * steps[j]);
      }
    }
  };
  Eigen::MatrixXd jac;
  // Each iteration re-weights the channels, then takes one projected
  // Levenberg-Marquardt step on data + prior residuals within the box.
  for (int it = 0; it < 80; ++it) {
    residuals(v, d, begin, end, th.data(), 1.0, 1.0, &r);
    channel_weights(r, regularised, &wy, &wa);
    residuals(v, d, begin, end, th.data(), wy, wa, &r);
    const double cost = cost_of(r, b, free, th);
    jacobian(th, &jac);
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), static_cast<Eigen::Index>(r.size()));
    Eigen::MatrixXd a = jac.transpose() * jac;
    Eigen::VectorXd g = jac.transpose() * rv;
    for (Eigen::Index jj = 0; jj < nfree; ++jj) {
      const std::size_t j = free[static_cast<std::size_t>(jj)];
      const double p = 1.0 / (b.prior_sigma[j] * b.prior_sigma[j]);
      a(jj, jj) += p;
      g(jj) += p * (th[j] - b.prior_mean[j]);
    }
    bool accepted = false;
    std::array<double, 6> trial{};
    double max_step = 0;
    for (int tries = 0; tries < 20 && !accepted; ++tries) {
      Eigen::MatrixXd m = a;
      for (Eigen::Index j = 0; j < nfree; ++j) m(j, j) *= 1.0 + lambda;
      const Eigen::VectorXd step = -m.ldlt().solve(g);
      trial = th;
      max_step = 0;
      for (Eigen::Index jj = 0; jj < nfree; ++jj) {
        const std::size_t j = free[static_cast<std::size_t>(jj)];
        // Stiffness steps within a factor of e so the free-run model stays sane.
        const double sj = j < 2 ? std::clamp(step(jj), -1.0, 1.0) : step(jj);
        trial[j] = std::clamp(th[j] + sj, b.lo[j], b.hi[j]);
        max_step = std::max(max_step, std::fabs(trial[j] - th[j]));
      }
      residuals(v, d, begin, end, trial.data(), wy, wa, &rp);
      if (cost_of(rp, b, free, trial) < cost) {
        accepted = true;
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 10.0;
      }
    }
    fit.iterations = it + 1;
    if (!accepted) {
      fit.converged = true;
      break;
    }
    th = trial;
    if (max_step < 1e-7) {
      fit.converged = true;
      break;
    }
  }
  fit.cf_npr = std::exp(th[0]);
  fit.cr_npr = std::exp(th[1]);
  fit.steering_offset_rad = th[2];
  fit.yaw_rate_offset_radps = th[3];
  fit.lateral_accel_offset_mps2 = th[4];
  fit.yaw_inertia_kgm2 = v.estimator.vehicle.yaw_inertia_kgm2 * std::exp(th[5]);
  residuals(v, d, begin, end, th.data(), 1.0, 1.0, &r);
  if (!regularised) {
    channel_weights(r, false, &wy, &wa);
    fit.yaw_rate_rms_radps = 1.0 / wy;
    fit.lateral_accel_rms_mps2 = 1.0 / wa;
    return out;
  }
  // Posterior information at the optimum (weights frozen there).
  channel_weights(r, regularised, &wy, &wa);
  residuals(v, d, begin, end, th.data(), wy, wa, &r);
  jacobian(th, &jac);
  const Eigen::MatrixXd info_data = jac.transpose() * jac;
  Eigen::MatrixXd info_post = info_data;
  Eigen::VectorXd scale(nfree);
  for (Eigen::Index jj = 0; jj < nfree; ++jj) {
    const std::size_t j = free[static_cast<std::size_t>(jj)];
    info_post(jj, jj) += 1.0 / (b.prior_sigma[j] * b.prior_sigma[j]);
    scale(jj) = b.prior_sigma[j];
  }
  // Condition of the data information relative to the prior (dimensionless).
  const Eigen::MatrixXd rel = scale.asDiagonal() * info_data * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(rel);
  const double lmin = eig.eigenvalues().minCoeff();
  const double lmax = eig.eigenvalues().maxCoeff();
  out.fisher_condition = lmin > lmax * std::numeric_limits<double>::epsilon()
                             ? lmax / lmin
                             : std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd cov = info_post.inverse();
  const auto& vp = v.estimator.vehicle;
  for (Eigen::Index jj = 0; jj < nfree; ++jj) {
    const std::size_t j = free[static_cast<std::size_t>(jj)];
    const double se = std::sqrt(std::max(cov(jj, jj), 0.0));
    FittedValue fv;
    fv.at_bound = std::isfinite(b.lo[j]) && (th[j] - b.lo[j] < 1e-6 || b.hi[j] - th[j] < 1e-6);
    switch (j) {
      case 0:
        fv = {"cornering_stiffness_front_npr", vp.cornering_stiffness_front_npr, std::exp(th[0]),
              std::exp(th[0]) * se, fv.at_bound};
        break;
      case 1:
        fv = {"cornering_stiffness_rear_npr", vp.cornering_stiffness_rear_npr, std::exp(th[1]),
              std::exp(th[1]) * se, fv.at_bound};
        break;
      case 2:
        fv = {"steering_offset_rad", 0.0, th[2], se, false};
        break;
      case 3:
        fv = {"yaw_rate_offset_radps", 0.0, th[3], se, false};
        break;
      case 4:
        fv = {"lateral_accel_offset_mps2", 0.0, th[4], se, false};
        break;
      default:
        fv = {"yaw_inertia_kgm2", vp.yaw_inertia_kgm2, vp.yaw_inertia_kgm2 * std::exp(th[5]),
              vp.yaw_inertia_kgm2 * std::exp(th[5]) * se, fv.at_bound};
        break;
    }
    out.values.push_back(fv);
    out.theta.push_back(th[j]);
  }
  out.weight_yaw = wy;
  out.weight_ay = wa;
  output_error_rms(v, d, begin, end, fit.cf_npr, fit.cr_npr, &fit.yaw_rate_rms_radps,
                   &fit.lateral_accel_rms_mps2);
  return out;
}

}  // namespace

RegularisedFit fit_regularised(const VehicleFile& v, const Dataset& d, std::size_t begin,
                               std::size_t end, const CalibrationOptions& o) {
  return output_error_fit(v, d, begin, end, o, true);
}

StiffnessFit fit_cornering_stiffness(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                     std::size_t end, bool fit_offsets, bool fit_inertia) {
  CalibrationOptions o;
  o.fit_offsets = fit_offsets;
  o.fit_inertia = fit_inertia;
  return output_error_fit(v, d, begin, end, o, false).fit;
}

namespace {

// Drive checks on rows [0, rows): an empty string when the drive may be fitted.
std::string drive_refusal(const VehicleFile& v, const Dataset& d, std::size_t rows,
                          const CalibrationOptions& o) {
  const CalibrationLimits& l = o.limits;
  const double dt = v.estimator.sample_period_s;
  const double vmin = v.estimator.limits.min_speed_mps;
  std::size_t fused = 0;
  std::size_t fast = 0;
  std::size_t saturated = 0;
  double ay2 = 0;
  const double ay_linear = l.linear_range_fraction_of_mu_g * o.road_mu * 9.80665;
  const auto win = static_cast<std::size_t>(std::lround(kSpinWindowS / dt));
  double rate_sum = 0;
  std::size_t rate_n = 0;
  double worst_rate = 0;
  double worst_rate_t = 0;
  std::vector<double> rate(rows, 0.0);
  for (std::size_t k = 0; k < rows; ++k) {
    const double u = d.speed_mps[k];
    if (u >= vmin) {
      ++fused;
      ay2 += d.lateral_accel_mps2[k] * d.lateral_accel_mps2[k];
      if (std::fabs(d.lateral_accel_mps2[k]) > ay_linear) ++saturated;
      // Kinematic sideslip rate beta' = a_y / u - r (small angles).
      rate[k] = d.lateral_accel_mps2[k] / u - d.yaw_rate_radps[k];
    }
    if (u >= l.fast_speed_mps) ++fast;
    rate_sum += rate[k];
    ++rate_n;
    if (rate_n > win) {
      rate_sum -= rate[k - win];
      --rate_n;
    }
    const double mean_rate = rate_sum / static_cast<double>(rate_n);
    if (rate_n == win && std::fabs(mean_rate) > worst_rate) {
      worst_rate = std::fabs(mean_rate);
      worst_rate_t = d.t_s[k];
    }
  }
  const double fused_s = static_cast<double>(fused) * dt;
  if (fused_s < l.min_fused_duration_s) {
    return fmt::format("too short: {:.1f} s above the minimum speed {:.1f} m/s (need {:.0f} s)",
                       fused_s, vmin, l.min_fused_duration_s);
  }
  const double fast_s = static_cast<double>(fast) * dt;
  if (fast_s < l.min_fast_duration_s) {
    return fmt::format("too slow: {:.1f} s at >= {:.0f} m/s (need {:.0f} s)", fast_s,
                       l.fast_speed_mps, l.min_fast_duration_s);
  }
  const double ay_rms = std::sqrt(ay2 / static_cast<double>(fused));
  if (ay_rms < l.min_lateral_accel_rms_mps2) {
    return fmt::format("too straight: a_y RMS {:.3f} m/s^2 (need {:.2f})", ay_rms,
                       l.min_lateral_accel_rms_mps2);
  }
  const double sat_frac = static_cast<double>(saturated) / static_cast<double>(fused);
  if (sat_frac > l.max_saturated_fraction) {
    return fmt::format(
        "leaves the linear range (saturation): |a_y| > {:.2f} m/s^2 ({:.2f} x mu g, mu {:.2f}) on "
        "{:.1f} % of the samples (allowed {:.1f} %)",
        ay_linear, l.linear_range_fraction_of_mu_g, o.road_mu, 100.0 * sat_frac,
        100.0 * l.max_saturated_fraction);
  }
  if (worst_rate > l.max_sideslip_rate_radps) {
    return fmt::format(
        "leaves the linear range (spin or slide): |a_y/u - r| over {:.1f} s reaches {:.3f} rad/s "
        "at t = {:.2f} s (allowed {:.2f})",
        kSpinWindowS, worst_rate, worst_rate_t, l.max_sideslip_rate_radps);
  }
  return {};
}

// Hessian of the total innovation NLL in log sigma by central differences:
// standard errors of the noise sigmas.
std::array<double, 4> noise_std_errors(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                       std::size_t end, const core::FactorNoise<double>& n) {
  std::array<double, 4> th = {std::log(n.beta_dynamics_rad), std::log(n.yaw_rate_dynamics_radps),
                              std::log(n.yaw_rate_meas_radps), std::log(n.lateral_accel_mps2)};
  const double count = static_cast<double>(end - begin);
  auto f = [&](const std::array<double, 4>& t) {
    core::FactorNoise<double> m = n;
    m.beta_dynamics_rad = std::exp(t[0]);
    m.yaw_rate_dynamics_radps = std::exp(t[1]);
    m.yaw_rate_meas_radps = std::exp(t[2]);
    m.lateral_accel_mps2 = std::exp(t[3]);
    return count * innovation_nll(v, d, begin, end, m);
  };
  const double h = 0.02;
  Eigen::Matrix4d hess;
  const double f0 = f(th);
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = i; j < 4; ++j) {
      auto at = [&](double si, double sj) {
        std::array<double, 4> t = th;
        t[i] += si * h;
        t[j] += sj * h;
        return f(t);
      };
      const double hij = i == j ? (at(1, 0) - 2.0 * f0 + at(-1, 0)) / (h * h)
                                : (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * h * h);
      hess(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = hij;
      hess(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = hij;
    }
  }
  std::array<double, 4> se{};
  const Eigen::Matrix4d cov = hess.inverse();
  for (std::size_t i = 0; i < 4; ++i) {
    const double c = cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
    se[i] = std::exp(th[i]) * std::sqrt(std::max(c, 0.0));
  }
  return se;
}

}  // namespace

std::size_t calibration_rows(std::size_t drive_rows, double fit_fraction,
                             const std::optional<std::size_t>& fit_rows) {
  if (!(fit_fraction > 0.0 && fit_fraction <= 1.0)) {
    throw InputError(fmt::format("option --fit-fraction: {} is outside (0, 1]", fit_fraction));
  }
  std::size_t rows =
      fit_fraction == 0.5
          ? drive_rows / 2
          : static_cast<std::size_t>(std::floor(fit_fraction * static_cast<double>(drive_rows)));
  if (fit_rows) {
    rows = *fit_rows;
    if (rows < 100 || rows > drive_rows) {
      throw InputError(fmt::format("option --fit-rows: {} is outside 100..{} (rows of the drive)",
                                   rows, drive_rows));
    }
    return rows;
  }
  // The row count came from --fit-fraction: blame that option, not --fit-rows the user never gave.
  if (rows < 100) {
    throw InputError(
        fmt::format("option --fit-fraction: {} of the drive's {} rows is {} rows; calibration "
                    "needs at least 100",
                    fit_fraction, drive_rows, rows));
  }
  return rows;
}

CalibrationResult calibrate(const VehicleFile& start, const Dataset& d,
                            const CalibrationOptions& o) {
  CalibrationResult res;
  res.vehicle = start;
  const std::size_t rows = o.rows == 0 ? d.size() : o.rows;
  res.rows = rows;
  if (rows > d.size() || rows < 2) {
    throw InputError(fmt::format("calibrate: rows {} outside 2..{}", rows, d.size()));
  }
  if (!(o.validation_fraction > 0.0 && o.validation_fraction < 1.0)) {
    throw InputError(
        fmt::format("option --validation-fraction: {} is outside (0, 1)", o.validation_fraction));
  }
  const double raise_limit = o.limits.max_rear_stiffness_raise;
  if (!(raise_limit >= 1.0 && raise_limit <= o.prior.stiffness_max_ratio)) {
    throw InputError(fmt::format("option --max-rear-stiffness-raise: {} is outside [1, {}]",
                                 raise_limit, o.prior.stiffness_max_ratio));
  }
  auto refuse = [&](std::string why) {
    res.refused = true;
    res.reason = std::move(why);
    res.vehicle = start;
    return res;
  };
  res.fit_end = rows - static_cast<std::size_t>(
                           std::floor(o.validation_fraction * static_cast<double>(rows)));
  std::string why = drive_refusal(start, d, rows, o);
  if (!why.empty()) return refuse(why);
  VehicleFile v = start;
  const double dt = start.estimator.sample_period_s;
  if (o.fit_stiffness) {
    const RegularisedFit rf = fit_regularised(start, d, 0, res.fit_end, o);
    res.values = rf.values;
    res.fisher_condition = rf.fisher_condition;
    res.iterations = rf.fit.iterations;
    for (const FittedValue& fv : rf.values) {
      if (fv.at_bound) {
        return refuse(fmt::format(
            "{} reached its physical bound ({:.6g}, start {:.6g}): the drive is not explained by "
            "the linear single-track model",
            fv.name, fv.value, fv.start));
      }
    }
    if (!(rf.fisher_condition <= o.limits.max_fisher_condition)) {
      return refuse(fmt::format(
          "not informative: condition of the Fisher information {:.3g} (allowed {:.3g})",
          rf.fisher_condition, o.limits.max_fisher_condition));
    }
    const CalibrationPrior& p = o.prior;
    for (const FittedValue& fv : rf.values) {
      double prior_sigma = 0;
      if (fv.name == "yaw_inertia_kgm2") {
        prior_sigma = p.log_inertia_sigma;
      } else if (fv.name.rfind("cornering_stiffness", 0) == 0) {
        prior_sigma = p.log_stiffness_sigma;
      } else {
        continue;  // nuisance offsets
      }
      const double rel_se = fv.std_error / fv.value;
      if (rel_se > o.limits.max_se_over_prior * prior_sigma) {
        return refuse(fmt::format(
            "not informative about {}: relative standard error {:.3f} vs prior {:.2f} (allowed "
            "{:.2f} x prior)",
            fv.name, rel_se, prior_sigma, o.limits.max_se_over_prior));
      }
    }
    const double rear_raise = rf.fit.cr_npr / start.estimator.vehicle.cornering_stiffness_rear_npr;
    if (!(rear_raise <= o.limits.max_rear_stiffness_raise)) {
      return refuse(fmt::format(
          "raises cornering_stiffness_rear_npr {:.6g} -> {:.6g} (x{:.4f}, allowed x{:.2f}): a "
          "stiffer rear axle makes a linear estimator state a smaller |beta|, so calibration only "
          "lowers C_r (--max-rear-stiffness-raise; not a property of the drive)",
          start.estimator.vehicle.cornering_stiffness_rear_npr, rf.fit.cr_npr, rear_raise,
          o.limits.max_rear_stiffness_raise));
    }
    v.estimator.vehicle.cornering_stiffness_front_npr = rf.fit.cf_npr;
    v.estimator.vehicle.cornering_stiffness_rear_npr = rf.fit.cr_npr;
    if (o.fit_inertia) v.estimator.vehicle.yaw_inertia_kgm2 = rf.fit.yaw_inertia_kgm2;
    const core::ParamCheck pc = core::validate(v.estimator.vehicle);
    if (!pc.ok()) {
      return refuse(fmt::format("fitted [vehicle] {} {}", pc.bad_field, pc.reason));
    }
    // Held-out output error, no offsets (what the written file will do).
    VehicleFile vs = start;
    output_error_rms(vs, d, res.fit_end, rows, vs.estimator.vehicle.cornering_stiffness_front_npr,
                     vs.estimator.vehicle.cornering_stiffness_rear_npr, &res.heldout_yaw_rms_start,
                     &res.heldout_ay_rms_start);
    output_error_rms(v, d, res.fit_end, rows, rf.fit.cf_npr, rf.fit.cr_npr,
                     &res.heldout_yaw_rms_fit, &res.heldout_ay_rms_fit);
    const double eps = std::numeric_limits<double>::min();
    const double ratio =
        0.5 * (res.heldout_yaw_rms_fit * res.heldout_yaw_rms_fit /
                   std::max(res.heldout_yaw_rms_start * res.heldout_yaw_rms_start, eps) +
               res.heldout_ay_rms_fit * res.heldout_ay_rms_fit /
                   std::max(res.heldout_ay_rms_start * res.heldout_ay_rms_start, eps));
    if (!(1.0 - ratio > o.limits.min_heldout_improvement)) {
      return refuse(fmt::format(
          "the fit does not improve the held-out output error (rows [{}, {}), {:.1f} s): yaw "
          "rate RMS {:.5f} -> {:.5f} rad/s, a_y RMS {:.4f} -> {:.4f} m/s^2, cost x{:.3f}",
          res.fit_end, rows, static_cast<double>(rows - res.fit_end) * dt,
          res.heldout_yaw_rms_start, res.heldout_yaw_rms_fit, res.heldout_ay_rms_start,
          res.heldout_ay_rms_fit, ratio));
    }
  }
  if (o.fit_noise) {
    const NoiseFit nf = fit_factor_noise_bounded(v, d, 0, res.fit_end, o.noise_bounds);
    res.heldout_nll_start = innovation_nll(v, d, res.fit_end, rows, v.estimator.noise);
    res.heldout_nll_fit = innovation_nll(v, d, res.fit_end, rows, nf.noise);
    const std::array<double, 4> se = noise_std_errors(v, d, 0, res.fit_end, nf.noise);
    const auto& b = o.noise_bounds;
    const auto& n0 = v.estimator.noise;
    const auto& n1 = nf.noise;
    auto bounded = [](double x, const double* r) {
      return x <= r[0] * (1.0 + 1e-3) || x >= r[1] * (1.0 - 1e-3);
    };
    res.values.push_back({"beta_dynamics_rad", n0.beta_dynamics_rad, n1.beta_dynamics_rad, se[0],
                          bounded(n1.beta_dynamics_rad, b.beta_dynamics_rad)});
    res.values.push_back({"yaw_rate_dynamics_radps", n0.yaw_rate_dynamics_radps,
                          n1.yaw_rate_dynamics_radps, se[1],
                          bounded(n1.yaw_rate_dynamics_radps, b.yaw_rate_dynamics_radps)});
    res.values.push_back({"yaw_rate_meas_radps", n0.yaw_rate_meas_radps, n1.yaw_rate_meas_radps,
                          se[2], bounded(n1.yaw_rate_meas_radps, b.yaw_rate_meas_radps)});
    res.values.push_back({"lateral_accel_mps2", n0.lateral_accel_mps2, n1.lateral_accel_mps2, se[3],
                          bounded(n1.lateral_accel_mps2, b.lateral_accel_mps2)});
    if (!(res.heldout_nll_fit < res.heldout_nll_start)) {
      return refuse(fmt::format(
          "the noise fit does not improve the held-out innovation likelihood (NLL/sample {:.4f} "
          "-> {:.4f})",
          res.heldout_nll_start, res.heldout_nll_fit));
    }
    v.estimator.noise = nf.noise;
  }
  res.vehicle = v;
  return res;
}

}  // namespace sideslip::host
