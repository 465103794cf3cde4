#include "host/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include <Eigen/Dense>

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
      x = core::predict_state(t, x, d.steering_angle_rad[k - 1]);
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
               const double* th, double w_yaw, double w_ay, std::vector<double>* out) {
  const double cf = std::exp(th[0]);
  const double cr = std::exp(th[1]);
  const double d_off = th[2];
  const double r_off = th[3];
  const double ay_off = th[4];
  core::VehicleParams<double> p = v.estimator.vehicle;
  p.yaw_inertia_kgm2 *= std::exp(th[5]);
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
      x = core::predict_state(t, x, d.steering_angle_rad[k - 1] - d_off);
    }
    const core::RowVec2<double> h = core::lateral_accel_row(c, u);
    const double ay =
        h(0) * x(0) + h(1) * x(1) + c.front_stiffness_over_mass * (d.steering_angle_rad[k] - d_off);
    out->push_back(w_yaw * (d.yaw_rate_radps[k] - r_off - x(1)));
    out->push_back(w_ay * (d.lateral_accel_mps2[k] - ay_off - ay));
  }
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
                                     std::size_t end, bool fit_offsets, bool fit_inertia) {
  StiffnessFit fit;
  // theta = [log Cf, log Cr, steering offset, yaw-rate offset, a_y offset]
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(6);
  theta(0) = std::log(v.estimator.vehicle.cornering_stiffness_front_npr);
  theta(1) = std::log(v.estimator.vehicle.cornering_stiffness_rear_npr);
  output_error_rms(v, d, begin, end, std::exp(theta(0)), std::exp(theta(1)),
                   &fit.initial_yaw_rate_rms_radps, &fit.initial_lateral_accel_rms_mps2);
  double lambda = 1e-3;
  std::vector<double> r;
  std::vector<double> rp;
  std::vector<double> rm;
  const double steps[6] = {1e-4, 1e-4, 1e-5, 1e-5, 1e-3, 1e-4};
  std::vector<Eigen::Index> free = {0, 1};
  if (fit_inertia) free.push_back(5);
  if (fit_offsets) {
    free.push_back(2);
    free.push_back(3);
    free.push_back(4);
  }
  const auto nfree = static_cast<Eigen::Index>(free.size());
  auto channel_rms = [&](const Eigen::VectorXd& th, double* wy, double* wa) {
    residuals(v, d, begin, end, th.data(), 1.0, 1.0, &rp);
    double sy = 0, sa = 0;
    for (std::size_t i = 0; i + 1 < rp.size(); i += 2) {
      sy += rp[i] * rp[i];
      sa += rp[i + 1] * rp[i + 1];
    }
    const double n = static_cast<double>(std::max<std::size_t>(rp.size() / 2, 1));
    const double eps = std::numeric_limits<double>::min();
    *wy = 1.0 / std::max(std::sqrt(sy / n), eps);
    *wa = 1.0 / std::max(std::sqrt(sa / n), eps);
  };
  // Each iteration re-weights the channels by their residual RMS (concentrated
  // likelihood), then takes one Levenberg-Marquardt step.
  for (int it = 0; it < 80; ++it) {
    double wy = 0;
    double wa = 0;
    channel_rms(theta, &wy, &wa);
    residuals(v, d, begin, end, theta.data(), wy, wa, &r);
    double cost = 0;
    for (double x : r) cost += x * x;
    Eigen::MatrixXd jac(static_cast<Eigen::Index>(r.size()), nfree);
    for (Eigen::Index jj = 0; jj < nfree; ++jj) {
      const Eigen::Index j = free[static_cast<std::size_t>(jj)];
      Eigen::VectorXd tp = theta;
      Eigen::VectorXd tm = theta;
      tp(j) += steps[j];
      tm(j) -= steps[j];
      residuals(v, d, begin, end, tp.data(), wy, wa, &rp);
      residuals(v, d, begin, end, tm.data(), wy, wa, &rm);
      for (std::size_t i = 0; i < r.size(); ++i) {
        jac(static_cast<Eigen::Index>(i), jj) = (rp[i] - rm[i]) / (2.0 * steps[j]);
      }
    }
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), static_cast<Eigen::Index>(r.size()));
    const Eigen::MatrixXd a = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * rv;
    bool accepted = false;
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(6);
    for (int tries = 0; tries < 20 && !accepted; ++tries) {
      Eigen::MatrixXd b = a;
      for (Eigen::Index j = 0; j < nfree; ++j) b(j, j) *= 1.0 + lambda;
      const Eigen::VectorXd step = -b.ldlt().solve(g);
      for (Eigen::Index jj = 0; jj < nfree; ++jj)
        delta(free[static_cast<std::size_t>(jj)]) = step(jj);
      // Stiffness steps within a factor of e so the free-run model stays sane.
      delta(0) = std::clamp(delta(0), -1.0, 1.0);
      delta(1) = std::clamp(delta(1), -1.0, 1.0);
      const Eigen::VectorXd trial = theta + delta;
      residuals(v, d, begin, end, trial.data(), wy, wa, &rp);
      double c2 = 0;
      for (double x : rp) c2 += x * x;
      if (c2 < cost) {
        accepted = true;
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 10.0;
      }
    }
    fit.iterations = it + 1;
    if (!accepted) {
      fit.converged = true;  // no descent left at this weighting
      break;
    }
    theta += delta;
    if (delta.cwiseAbs().maxCoeff() < 1e-7) {
      fit.converged = true;
      break;
    }
  }
  fit.cf_npr = std::exp(theta(0));
  fit.cr_npr = std::exp(theta(1));
  fit.steering_offset_rad = theta(2);
  fit.yaw_rate_offset_radps = theta(3);
  fit.lateral_accel_offset_mps2 = theta(4);
  fit.yaw_inertia_kgm2 = v.estimator.vehicle.yaw_inertia_kgm2 * std::exp(theta(5));
  double wy = 0;
  double wa = 0;
  channel_rms(theta, &wy, &wa);
  fit.yaw_rate_rms_radps = 1.0 / wy;
  fit.lateral_accel_rms_mps2 = 1.0 / wa;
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
