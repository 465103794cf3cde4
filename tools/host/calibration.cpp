#include "host/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "sideslip/core/bicycle_model.hpp"

namespace sideslip::host {

namespace {

struct Sse {
  double yaw{0};
  double ay{0};
  std::size_t n{0};
};

// Free-run simulation of the estimator's discrete model from measured u, delta.
// Below min_speed the model is not valid: the state restarts from [0, r_meas].
Sse simulate_output_error(const VehicleFile& v, const Dataset& d, std::size_t begin,
                          std::size_t end, double cf, double cr) {
  core::VehicleParams<double> p = v.estimator.vehicle;
  p.cornering_stiffness_front_npr = cf;
  p.cornering_stiffness_rear_npr = cr;
  const auto c = core::ModelConstants<double>::make(p, v.estimator.sample_period_s);
  const double vmin = v.estimator.limits.min_speed_mps;
  Sse s;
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
      const core::Vec2<double> fx = core::mul(t.f, x);
      x(0) = fx(0) + t.g(0) * d.steering_angle_rad[k - 1];
      x(1) = fx(1) + t.g(1) * d.steering_angle_rad[k - 1];
    }
    const core::RowVec2<double> h = core::lateral_accel_row(c, u);
    const double ay =
        h(0) * x(0) + h(1) * x(1) + c.front_stiffness_over_mass * d.steering_angle_rad[k];
    const double ey = d.yaw_rate_radps[k] - x(1);
    const double ea = d.lateral_accel_mps2[k] - ay;
    s.yaw += ey * ey;
    s.ay += ea * ea;
    ++s.n;
  }
  return s;
}

// Residual vector for LM, weighted by the channel sigmas.
void residuals(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
               double cf, double cr, double w_yaw, double w_ay, std::vector<double>* out) {
  core::VehicleParams<double> p = v.estimator.vehicle;
  p.cornering_stiffness_front_npr = cf;
  p.cornering_stiffness_rear_npr = cr;
  const auto c = core::ModelConstants<double>::make(p, v.estimator.sample_period_s);
  const double vmin = v.estimator.limits.min_speed_mps;
  out->clear();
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
      const core::Vec2<double> fx = core::mul(t.f, x);
      x(0) = fx(0) + t.g(0) * d.steering_angle_rad[k - 1];
      x(1) = fx(1) + t.g(1) * d.steering_angle_rad[k - 1];
    }
    const core::RowVec2<double> h = core::lateral_accel_row(c, u);
    const double ay =
        h(0) * x(0) + h(1) * x(1) + c.front_stiffness_over_mass * d.steering_angle_rad[k];
    out->push_back(w_yaw * (d.yaw_rate_radps[k] - x(1)));
    out->push_back(w_ay * (d.lateral_accel_mps2[k] - ay));
  }
}

double sum_sq(const std::vector<double>& r) {
  double s = 0;
  for (double x : r) s += x * x;
  return s;
}

}  // namespace

void output_error_rms(const VehicleFile& v, const Dataset& d, std::size_t begin, std::size_t end,
                      double cf, double cr, double* yaw_rms, double* ay_rms) {
  const Sse s = simulate_output_error(v, d, begin, end, cf, cr);
  const double n = static_cast<double>(std::max<std::size_t>(s.n, 1));
  *yaw_rms = std::sqrt(s.yaw / n);
  *ay_rms = std::sqrt(s.ay / n);
}

StiffnessFit fit_cornering_stiffness(const VehicleFile& v, const Dataset& d, std::size_t begin,
                                     std::size_t end) {
  StiffnessFit fit;
  std::array<double, 2> theta = {std::log(v.estimator.vehicle.cornering_stiffness_front_npr),
                                 std::log(v.estimator.vehicle.cornering_stiffness_rear_npr)};
  output_error_rms(v, d, begin, end, std::exp(theta[0]), std::exp(theta[1]),
                   &fit.initial_yaw_rate_rms_radps, &fit.initial_lateral_accel_rms_mps2);
  double lambda = 1e-3;
  std::vector<double> r;
  std::vector<double> rp;
  std::vector<double> rm;
  std::array<std::vector<double>, 2> jac;
  const double step = 1e-4;
  // Outer loop: re-weight the channels by their residual RMS (concentrated
  // likelihood); inner: one LM step each.
  for (int it = 0; it < 60; ++it) {
    double yaw_rms = 0;
    double ay_rms = 0;
    output_error_rms(v, d, begin, end, std::exp(theta[0]), std::exp(theta[1]), &yaw_rms, &ay_rms);
    const double eps = std::numeric_limits<double>::min();
    const double wy = 1.0 / std::max(yaw_rms, eps);
    const double wa = 1.0 / std::max(ay_rms, eps);
    residuals(v, d, begin, end, std::exp(theta[0]), std::exp(theta[1]), wy, wa, &r);
    const double cost = sum_sq(r);
    for (std::size_t j = 0; j < 2; ++j) {
      std::array<double, 2> tp = theta;
      std::array<double, 2> tm = theta;
      tp[j] += step;
      tm[j] -= step;
      residuals(v, d, begin, end, std::exp(tp[0]), std::exp(tp[1]), wy, wa, &rp);
      residuals(v, d, begin, end, std::exp(tm[0]), std::exp(tm[1]), wy, wa, &rm);
      jac[j].resize(r.size());
      for (std::size_t i = 0; i < r.size(); ++i) jac[j][i] = (rp[i] - rm[i]) / (2.0 * step);
    }
    double a00 = 0, a01 = 0, a11 = 0, g0 = 0, g1 = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      a00 += jac[0][i] * jac[0][i];
      a01 += jac[0][i] * jac[1][i];
      a11 += jac[1][i] * jac[1][i];
      g0 += jac[0][i] * r[i];
      g1 += jac[1][i] * r[i];
    }
    bool accepted = false;
    std::array<double, 2> delta{0, 0};
    for (int tries = 0; tries < 20 && !accepted; ++tries) {
      const double b00 = a00 * (1.0 + lambda);
      const double b11 = a11 * (1.0 + lambda);
      const double det = b00 * b11 - a01 * a01;
      delta = {-(b11 * g0 - a01 * g1) / det, -(-a01 * g0 + b00 * g1) / det};
      // Keep each step within a factor of e so the free-run model stays sane.
      for (double& dlt : delta) dlt = std::clamp(dlt, -1.0, 1.0);
      residuals(v, d, begin, end, std::exp(theta[0] + delta[0]), std::exp(theta[1] + delta[1]), wy,
                wa, &rp);
      if (sum_sq(rp) < cost) {
        accepted = true;
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 10.0;
      }
    }
    fit.iterations = it + 1;
    if (!accepted) {
      fit.converged = true;  // no descent direction left at this weighting
      break;
    }
    theta[0] += delta[0];
    theta[1] += delta[1];
    if (std::fabs(delta[0]) < 1e-7 && std::fabs(delta[1]) < 1e-7) {
      fit.converged = true;
      break;
    }
  }
  fit.cf_npr = std::exp(theta[0]);
  fit.cr_npr = std::exp(theta[1]);
  output_error_rms(v, d, begin, end, fit.cf_npr, fit.cr_npr, &fit.yaw_rate_rms_radps,
                   &fit.lateral_accel_rms_mps2);
  return fit;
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
      const double dl = d.steering_angle_rad[k - 1];
      const double nx0 = t.f(0, 0) * x0 + t.f(0, 1) * x1 + t.g(0) * dl;
      const double nx1 = t.f(1, 0) * x0 + t.f(1, 1) * x1 + t.g(1) * dl;
      x0 = nx0;
      x1 = nx1;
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

NoiseFit fit_factor_noise(const VehicleFile& v, const Dataset& d, std::size_t begin,
                          std::size_t end) {
  using Vec4 = std::array<double, 4>;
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
    for (double t : th) {
      if (!(t > -25.0 && t < 5.0)) return std::numeric_limits<double>::max();
    }
    return innovation_nll(v, d, begin, end, to_noise(th));
  };
  const auto& n0 = v.estimator.noise;
  // Start from the authors' sigmas, except a_y: their 7 m/s^2 is a weighting
  // choice, not a noise level; start at 0.5 m/s^2.
  Vec4 start = {std::log(n0.beta_dynamics_rad), std::log(n0.yaw_rate_dynamics_radps),
                std::log(n0.yaw_rate_meas_radps), std::log(0.5)};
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

}  // namespace sideslip::host
