// Saturating-tyre Gauss-Newton smoother (core/nonlinear_smoother.hpp) against
// independent references: std::tanh/std::exp, central finite differences, the
// linear marginal smoother in the linear limit, a dense Levenberg-Marquardt
// solve of the same window written here from the model equations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/sideslip.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

TEST(TyreModel, DeterministicTanhAndExpMatchLibm) {
  for (double z = -25.0; z <= 25.0; z += 0.0137) {
    EXPECT_NEAR(det_tanh(z), std::tanh(z), 4e-16) << z;
    EXPECT_NEAR(det_tanh(static_cast<float>(z)), std::tanh(static_cast<float>(z)), 3e-7F) << z;
  }
  // Relative accuracy at tiny arguments (the linear limit of the tyre).
  for (double z : {1e-300, 1e-12, 3e-7, 1e-3, 0.17}) {
    EXPECT_NEAR(det_tanh(z) / std::tanh(z), 1.0, 4e-16) << z;
    EXPECT_NEAR(det_tanh(-z) / std::tanh(-z), 1.0, 4e-16) << z;
  }
  for (double y = 0.0; y <= 40.0; y += 0.0731) {
    EXPECT_NEAR(det_exp_neg(y) / std::exp(-y), 1.0, 6e-16) << y;
  }
  // float's shorter series (kExpm1SeriesTerms): within a few float epsilons of the exact value,
  // relative, over the series range and beyond (each evaluated in double from the float input).
  const double eps_f = static_cast<double>(std::numeric_limits<float>::epsilon());
  for (float z : {1e-30F, 1e-12F, 3e-7F, 1e-3F, 0.05F, 0.1F, 0.17F, 0.173F, 0.2F, 1.0F, 3.0F}) {
    const double exact = std::tanh(static_cast<double>(z));
    EXPECT_NEAR(static_cast<double>(det_tanh(z)) / exact, 1.0, 3.0 * eps_f) << z;
    EXPECT_NEAR(static_cast<double>(det_tanh(-z)) / -exact, 1.0, 3.0 * eps_f) << z;
  }
  for (float y = 0.0F; y <= 40.0F; y += 0.0731F) {
    const double exact = std::exp(-static_cast<double>(y));
    EXPECT_NEAR(static_cast<double>(det_exp_neg(y)) / exact, 1.0, 4.0 * eps_f) << y;
  }
}

TEST(TyreModel, ForceSlopeAndPeak) {
  AxleTyre<double> t;
  t.stiffness_npr = 130000.0;
  t.peak_force_n = 8000.0;
  // Hand values: F = D tanh(C a / D).
  const AxleForce<double> f = axle_force(t, 0.05, 1.0);
  EXPECT_NEAR(f.force_n, 8000.0 * std::tanh(130000.0 * 0.05 / 8000.0), 1e-9);
  EXPECT_NEAR(axle_force(t, 1e-9, 1.0).force_n / 1e-9, 130000.0, 1e-4);  // slope C
  EXPECT_NEAR(axle_force(t, 2.0, 1.0).force_n, 8000.0, 1e-6);            // saturates at D
  EXPECT_NEAR(axle_force(t, -2.0, 1.0).force_n, -8000.0, 1e-6);
  // Derivatives vs central differences.
  for (double a : {-0.2, -0.03, 0.0, 0.01, 0.08}) {
    for (double s : {0.7, 1.0, 1.3}) {
      const AxleForce<double> g = axle_force(t, a, s);
      const double h = 1e-7;
      const double da =
          (axle_force(t, a + h, s).force_n - axle_force(t, a - h, s).force_n) / (2 * h);
      const double ds =
          (axle_force(t, a, s + h).force_n - axle_force(t, a, s - h).force_n) / (2 * h);
      EXPECT_NEAR(g.d_alpha, da, 1e-6 * std::max(1.0, std::fabs(da))) << a << " " << s;
      EXPECT_NEAR(g.d_scale, ds, 1e-6 * std::max(1.0, std::fabs(ds))) << a << " " << s;
    }
  }
}

// The demo sedan (vehicles/demo_sedan.toml), in double or float.
template <typename Scalar = double>
EstimatorConfig<Scalar> sedan_config() {
  EstimatorConfig<Scalar> c;
  c.vehicle.mass_kg = Scalar(1500.0);
  c.vehicle.yaw_inertia_kgm2 = Scalar(2500.0);
  c.vehicle.cog_to_front_axle_m = Scalar(1.2);
  c.vehicle.cog_to_rear_axle_m = Scalar(1.5);
  c.vehicle.cornering_stiffness_front_npr = Scalar(131981.2);
  c.vehicle.cornering_stiffness_rear_npr = Scalar(130428.4);
  c.vehicle.steering_ratio = Scalar(16.0);
  c.noise.lateral_accel_mps2 = Scalar(0.2);
  c.noise.yaw_rate_meas_radps = Scalar(5e-3);
  c.noise.beta_dynamics_rad = Scalar(5e-4);
  c.noise.yaw_rate_dynamics_radps = Scalar(3e-3);
  return c;
}

template <int N>
void check_factor_jacobians(const Eigen::Matrix<double, N, 1>& xp,
                            const Eigen::Matrix<double, N, 1>& xn, double u, double delta) {
  SaturatingConfig<double> sc;
  sc.front_mu = 0.9;
  sc.rear_mu = 0.8;
  sc.lateral_accel_gain = 1.05;
  const auto cfg = sedan_config();
  const auto m = SaturatingModel<double>::make(cfg, sc);
  SaturatingNoise<double> n{5e-4, 3e-3, 1e-3, 5e-3, 0.2};
  using V = Eigen::Matrix<double, N, 1>;
  using M = Eigen::Matrix<double, N, N>;
  V e;
  M jp;
  M jn;
  saturating_dynamics_factor<double, N>(m, n, xp, xn, u, delta, &e, &jp, &jn);
  Eigen::Matrix<double, 1, N> ja;
  double ea = 0;
  saturating_lateral_accel_factor<double, N>(m, xp, 7.0, u, delta, 0.2, &ea, &ja);
  for (int j = 0; j < N; ++j) {
    const double h = 1e-7;
    V a = xp;
    V b = xp;
    a(j) += h;
    b(j) -= h;
    V ea_p;
    V eb_p;
    saturating_dynamics_factor<double, N>(m, n, a, xn, u, delta, &ea_p, nullptr, nullptr);
    saturating_dynamics_factor<double, N>(m, n, b, xn, u, delta, &eb_p, nullptr, nullptr);
    const V fd_prev = (ea_p - eb_p) / (2 * h);
    V c = xn;
    V d = xn;
    c(j) += h;
    d(j) -= h;
    V ec;
    V ed;
    saturating_dynamics_factor<double, N>(m, n, xp, c, u, delta, &ec, nullptr, nullptr);
    saturating_dynamics_factor<double, N>(m, n, xp, d, u, delta, &ed, nullptr, nullptr);
    const V fd_next = (ec - ed) / (2 * h);
    double ya = 0;
    double yb = 0;
    saturating_lateral_accel_factor<double, N>(m, a, 7.0, u, delta, 0.2, &ya, nullptr);
    saturating_lateral_accel_factor<double, N>(m, b, 7.0, u, delta, 0.2, &yb, nullptr);
    for (int i = 0; i < N; ++i) {
      EXPECT_NEAR(jp(i, j), fd_prev(i), 1e-5 * std::max(1.0, std::fabs(fd_prev(i)))) << i << j;
      EXPECT_NEAR(jn(i, j), fd_next(i), 1e-5 * std::max(1.0, std::fabs(fd_next(i)))) << i << j;
    }
    const double fa = (ya - yb) / (2 * h);
    EXPECT_NEAR(ja(j), fa, 1e-5 * std::max(1.0, std::fabs(fa))) << j;
  }
}

TEST(SaturatingFactors, JacobiansMatchFiniteDifferences) {
  // Linear range, near the peak and beyond it, both signs.
  for (double beta : {-0.06, 0.0, 0.02}) {
    for (double r : {-0.4, 0.1, 0.5}) {
      for (double delta : {-0.05, 0.0, 0.08}) {
        Eigen::Vector2d xp(beta, r);
        Eigen::Vector2d xn(beta + 1e-3, r - 2e-3);
        check_factor_jacobians<2>(xp, xn, 18.0, delta);
        Eigen::Vector4d xp4(beta, r, 0.9, 1.15);
        Eigen::Vector4d xn4(beta + 1e-3, r - 2e-3, 0.91, 1.14);
        check_factor_jacobians<4>(xp4, xn4, 25.0, delta);
      }
    }
  }
}

// With mu huge the tanh is linear to far below double precision: the new
// smoother must reproduce the linear `marginal` fixed-lag smoother.
TEST(SaturatingSmoother, LinearLimitEqualsLinearMarginalSmoother) {
  const auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  const auto s = sideslip::test::synthetic_drive(1500);
  FixedLagSmootherWithoutMonitor<double, 5> lin;
  ASSERT_EQ(lin.configure(cfg), kStatusOk);
  SaturatingConfig<double> sc;
  sc.front_mu = 1e9;
  sc.rear_mu = 1e9;
  sc.gauss_newton_iterations = 2;
  // The model's own sigma is compared: the monitor's model band (added to every monitored
  // sigma) off.
  sc.monitor.model_sigma_base_rad = 0.0;
  sc.monitor.model_sigma_rear_slip_fraction = 0.0;
  auto nl = std::make_unique<SaturatingFixedLagSmoother<double, 5>>();
  ASSERT_EQ(nl->configure(cfg, sc), kStatusOk);
  double worst = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto a = lin.step(s[k]);
    const auto b = nl->step(s[k]);
    ASSERT_TRUE(is_valid(b.status)) << k;
    ASSERT_EQ(a.window_samples, b.window_samples);
    for (std::size_t lag = 0; lag < b.window_samples; ++lag) {
      Estimate<double> ea;
      Estimate<double> eb;
      ASSERT_TRUE(lin.estimate_at_lag(lag, &ea));
      ASSERT_TRUE(nl->estimate_at_lag(lag, &eb));
      EXPECT_NEAR(eb.state.beta_rad, ea.state.beta_rad, 1e-9) << k << " lag " << lag;
      EXPECT_NEAR(eb.state.yaw_rate_radps, ea.state.yaw_rate_radps, 1e-9) << k;
      EXPECT_NEAR(eb.beta_sigma_rad, ea.beta_sigma_rad, 1e-9) << k;
      worst = std::max(worst, std::fabs(eb.state.beta_rad - ea.state.beta_rad));
    }
  }
  RecordProperty("max_beta_difference_rad", std::to_string(worst));
}

// The saturating smoother's running fixed-point monitor sums (its default ring) against the
// re-summing ring, on a file whose stiffness is halved and a_y sigma understated (the NIS and
// drift rules fire): beta and r bit for bit the same (the monitor never moves the state), the
// verdicts the same on this drive, sigma_beta within the sums' quantisation (the bound is
// derived at KalmanFilter.RunningMonitorSumsMoveOnlySigmaWithinTheirQuantisation; the NIS here
// adds the dynamics residual's 2 dof a sample, so the inflation's relative bound is smaller).
TEST(SaturatingSmoother, RunningMonitorSumsMoveOnlySigmaWithinTheirQuantisation) {
  auto cfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
  cfg.vehicle.cornering_stiffness_front_npr *= 0.5;
  cfg.vehicle.cornering_stiffness_rear_npr *= 0.5;
  cfg.noise.lateral_accel_mps2 = 0.05;
  const auto s = sideslip::test::synthetic_drive(3000, 3);
  SaturatingConfig<double> sc;
  sc.front_mu = 0.9;
  sc.rear_mu = 0.9;
  auto running = std::make_unique<SaturatingFixedLagSmoother<double, 5>>();
  auto resum = std::make_unique<
      FixedLagWindow<SaturatingWindowModel<double, false, 8, ConsistencyMonitor<double>>, 5>>();
  ASSERT_EQ(running->configure(cfg, sc), kStatusOk);
  ASSERT_EQ(resum->configure(cfg, sc), kStatusOk);
  std::size_t flagged = 0;
  std::size_t inflated = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto a = running->step(s[k]);
    const auto b = resum->step(s[k]);
    ASSERT_EQ(a.status, b.status) << k;
    if ((a.status & kStatusModelMismatch) != 0U) ++flagged;
    if (b.sigma_inflation > 1.0) ++inflated;
    Estimate<double> ea;
    Estimate<double> eb;
    ASSERT_TRUE(running->estimate_at_lag(0, &ea));
    ASSERT_TRUE(resum->estimate_at_lag(0, &eb));
    ASSERT_EQ(ea.state.beta_rad, eb.state.beta_rad) << k;
    ASSERT_EQ(ea.state.yaw_rate_radps, eb.state.yaw_rate_radps) << k;
    const double d = std::fabs(ea.beta_sigma_rad - eb.beta_sigma_rad);
    worst = std::max(worst, d);
    ASSERT_LE(d, 1e-3 * eb.beta_sigma_rad + 3e-6) << k;
  }
  std::printf(
      "saturating running vs re-summed monitor: %zu of %zu flagged, %zu by NIS, max |dsigma| "
      "%.3g rad\n",
      flagged, s.size(), inflated, worst);
  EXPECT_GT(worst, 0.0);  // the two rings are different sums (not one type twice)
  EXPECT_GT(inflated, 100U);
  EXPECT_LT(flagged + 100U, s.size());
}

// A drive deep into saturation for the sedan with low friction (mu 0.5):
// measurements from the saturating model itself plus noise.
std::vector<Sample<double>> saturating_drive(std::size_t n, const SaturatingModel<double>& m) {
  std::vector<Sample<double>> s(n);
  unsigned state = 7;
  auto noise = [&state]() {
    state = state * 1664525U + 1013904223U;
    return static_cast<double>(state >> 8U) / 8388608.0 - 1.0;
  };
  Eigen::Vector2d x(0.0, 0.0);
  SaturatingNoise<double> unit{1, 1, 1, 1, 1};
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    s[k].speed_mps = 22.0;
    s[k].steering_angle_rad = 0.09 * std::sin(2.0 * t) + 0.04;
    double e = 0;
    saturating_lateral_accel_factor<double, 2>(m, x, 0.0, s[k].speed_mps, s[k].steering_angle_rad,
                                               1.0, &e, nullptr);
    s[k].lateral_accel_mps2 = -e + 0.1 * noise();
    s[k].yaw_rate_radps = x(1) + 0.004 * noise();
    Eigen::Vector2d r;
    saturating_dynamics_factor<double, 2>(m, unit, x, Eigen::Vector2d::Zero(), s[k].speed_mps,
                                          s[k].steering_angle_rad, &r, nullptr, nullptr);
    x = -r;
    x(0) += 2e-4 * noise();
    x(1) += 1e-3 * noise();
  }
  return s;
}

// Dense reference over states 0..K (K samples + the prediction): residuals
// written from the model equations with std::tanh, finite-difference
// Jacobians, Levenberg-Marquardt to convergence.
Eigen::VectorXd dense_lm(const EstimatorConfig<double>& cfg, double mu,
                         const std::vector<Sample<double>>& s, std::size_t k_samples) {
  const double m = cfg.vehicle.mass_kg;
  const double jz = cfg.vehicle.yaw_inertia_kgm2;
  const double lf = cfg.vehicle.cog_to_front_axle_m;
  const double lr = cfg.vehicle.cog_to_rear_axle_m;
  const double cf = cfg.vehicle.cornering_stiffness_front_npr;
  const double cr = cfg.vehicle.cornering_stiffness_rear_npr;
  const double df = mu * m * 9.80665 * lr / (lf + lr);
  const double dr = mu * m * 9.80665 * lf / (lf + lr);
  const double dt = cfg.sample_period_s;
  const auto& nz = cfg.noise;
  const int ns = static_cast<int>(k_samples) + 1;
  auto forces = [&](double beta, double r, double u, double delta, double* ff, double* fr) {
    *ff = df * std::tanh(cf * (delta - beta - lf * r / u) / df);
    *fr = dr * std::tanh(cr * (-beta + lr * r / u) / dr);
  };
  auto residuals = [&](const Eigen::VectorXd& x) {
    std::vector<double> e;
    e.push_back(x(0) / nz.initial_prior);
    e.push_back(x(1) / nz.initial_prior);
    for (int j = 0; j < ns - 1; ++j) {
      const Sample<double>& q = s[static_cast<std::size_t>(j)];
      const double b = x(2 * j);
      const double r = x(2 * j + 1);
      double ff = 0;
      double fr = 0;
      forces(b, r, q.speed_mps, q.steering_angle_rad, &ff, &fr);
      e.push_back((q.yaw_rate_radps - r) / nz.yaw_rate_meas_radps);
      e.push_back((q.lateral_accel_mps2 - (ff + fr) / m) / nz.lateral_accel_mps2);
      e.push_back((x(2 * j + 2) - b - dt * ((ff + fr) / (m * q.speed_mps) - r)) /
                  nz.beta_dynamics_rad);
      e.push_back((x(2 * j + 3) - r - dt * (lf * ff - lr * fr) / jz) / nz.yaw_rate_dynamics_radps);
    }
    return Eigen::Map<Eigen::VectorXd>(e.data(), static_cast<int>(e.size())).eval();
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * ns);
  double lambda = 1e-3;
  for (int it = 0; it < 200; ++it) {
    const Eigen::VectorXd e = residuals(x);
    Eigen::MatrixXd j(e.size(), x.size());
    for (int c = 0; c < x.size(); ++c) {
      Eigen::VectorXd a = x;
      Eigen::VectorXd b = x;
      const double h = 1e-7;
      a(c) += h;
      b(c) -= h;
      j.col(c) = (residuals(a) - residuals(b)) / (2 * h);
    }
    const Eigen::MatrixXd h = j.transpose() * j;
    const Eigen::VectorXd g = j.transpose() * e;
    Eigen::MatrixXd hd = h;
    hd.diagonal() *= 1.0 + lambda;
    const Eigen::VectorXd dx = -hd.ldlt().solve(g);
    if (residuals(x + dx).squaredNorm() < e.squaredNorm()) {
      x += dx;
      lambda *= 0.3;
    } else {
      lambda *= 10.0;
    }
    if (dx.cwiseAbs().maxCoeff() < 1e-14) break;
  }
  return x;
}

TEST(SaturatingSmoother, GaussNewtonConvergesToDenseLevenbergMarquardt) {
  auto cfg = sedan_config();
  const double mu = 0.5;
  SaturatingConfig<double> sc;
  sc.front_mu = mu;
  sc.rear_mu = mu;
  sc.gauss_newton_iterations = 8;
  const auto model = SaturatingModel<double>::make(cfg, sc);
  const auto s = saturating_drive(12, model);
  // Window 20 > samples: no state leaves, so the window is the whole problem.
  auto nl = std::make_unique<SaturatingFixedLagSmoother<double, 20>>();
  ASSERT_EQ(nl->configure(cfg, sc), kStatusOk);
  SaturatingOutput<double> out;
  for (const auto& q : s) out = nl->step(q);
  ASSERT_TRUE(is_valid(out.status));
  EXPECT_LT(out.last_step, 1e-12);  // converged within the iteration cap
  const Eigen::VectorXd ref = dense_lm(cfg, mu, s, s.size());
  // Saturated: at least one axle well past the linear range in the reference.
  double max_alpha_f = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double af = s[k].steering_angle_rad - ref(static_cast<int>(2 * k)) -
                      1.2 * ref(static_cast<int>(2 * k + 1)) / s[k].speed_mps;
    max_alpha_f = std::max(max_alpha_f, std::fabs(af));
  }
  EXPECT_GT(max_alpha_f * 131981.2 / (mu * 1500 * 9.80665 * 1.5 / 2.7), 1.0);
  for (std::size_t lag = 0; lag < s.size(); ++lag) {
    Estimate<double> e;
    ASSERT_TRUE(nl->estimate_at_lag(lag, &e));
    const int k = static_cast<int>(s.size() - 1 - lag);
    EXPECT_NEAR(e.state.beta_rad, ref(2 * k), 1e-9) << lag;
    EXPECT_NEAR(e.state.yaw_rate_radps, ref(2 * k + 1), 1e-9) << lag;
  }
}

template <bool Adapt>
double float_double_difference() {
  const auto cfg = sedan_config();
  SaturatingConfig<double> sc;
  sc.front_mu = 0.6;
  sc.rear_mu = 0.6;
  const auto s = saturating_drive(3000, SaturatingModel<double>::make(cfg, sc));
  const EstimatorConfig<float> cf = sedan_config<float>();
  SaturatingConfig<float> scf;
  scf.front_mu = 0.6F;
  scf.rear_mu = 0.6F;
  // The synthetic car spins (|beta| past the monitor's 0.5 rad divergence bound) on purpose:
  // this test compares the arithmetic of float and double, without the safety layer
  // (tested in tests/sim/test_consistency_monitor.cpp).
  sc.monitor.enabled = false;
  scf.monitor.enabled = false;
  auto d = std::make_unique<SaturatingFixedLagSmoother<double, 5, Adapt>>();
  auto f = std::make_unique<SaturatingFixedLagSmoother<float, 5, Adapt>>();
  EXPECT_EQ(d->configure(cfg, sc), kStatusOk);
  EXPECT_EQ(f->configure(cf, scf), kStatusOk);
  double worst = 0;
  for (const auto& q : s) {
    Sample<float> qf{static_cast<float>(q.speed_mps), static_cast<float>(q.steering_angle_rad),
                     static_cast<float>(q.lateral_accel_mps2),
                     static_cast<float>(q.yaw_rate_radps)};
    EXPECT_TRUE(is_valid(d->step(q).status));
    EXPECT_TRUE(is_valid(f->step(qf).status));
    Estimate<double> ed;
    Estimate<float> ef;
    EXPECT_TRUE(d->estimate_at_lag(0, &ed));
    EXPECT_TRUE(f->estimate_at_lag(0, &ef));
    worst = std::max(worst, std::fabs(ed.state.beta_rad - static_cast<double>(ef.state.beta_rad)));
  }
  return worst;
}

TEST(SaturatingSmoother, FloatAgreesWithDoubleOnASaturatingDrive) {
  // float carries ~7 digits; beta is O(0.05 rad) here: 1e-4 rad = 0.006 deg.
  const double plain = float_double_difference<false>();
  EXPECT_LT(plain, 1e-4);
  RecordProperty("max_beta_difference_rad", std::to_string(plain));
}

// The adaptive smoother in float was measured 4.5e-3 rad of beta off its double twin (the
// stiffness scales are weakly observable and float rounding moves them): it is refused at
// configuration, naming the setting, instead of running with that error.
TEST(SaturatingSmoother, FloatAdaptiveIsRefusedAtConfiguration) {
  const EstimatorConfig<float> cf = sedan_config<float>();
  SaturatingConfig<float> scf;
  auto f = std::make_unique<SaturatingFixedLagSmoother<float, 5, true>>();
  EXPECT_EQ(f->configure(cf, scf), kStatusInvalidConfig);
  ASSERT_NE(f->check().bad_field, nullptr);
  EXPECT_STREQ(f->check().bad_field, "adapt_stiffness");
  const auto out = f->step(Sample<float>{20.0F, 0.01F, 0.5F, 0.02F});
  EXPECT_NE(out.status & kStatusInvalidConfig, 0U);
  // The same configuration in float without adaptation, and in double with it, is accepted.
  auto plain = std::make_unique<SaturatingFixedLagSmoother<float, 5, false>>();
  EXPECT_EQ(plain->configure(cf, scf), kStatusOk);
  auto d = std::make_unique<SaturatingFixedLagSmoother<double, 5, true>>();
  EXPECT_EQ(d->configure(sedan_config(), SaturatingConfig<double>{}), kStatusOk);
}

// With the stiffness scales pinned (tiny prior and walk sigmas), the adaptive
// smoother is the non-adaptive one.
TEST(SaturatingSmoother, AdaptiveWithPinnedScalesEqualsNonAdaptive) {
  const auto cfg = sedan_config();
  SaturatingConfig<double> sc;
  sc.front_mu = 0.6;
  sc.rear_mu = 0.6;
  sc.stiffness_initial = 1e-7;
  sc.stiffness_walk = 1e-7;
  const auto s = saturating_drive(800, SaturatingModel<double>::make(cfg, sc));
  auto a = std::make_unique<SaturatingFixedLagSmoother<double, 5, true>>();
  auto b = std::make_unique<SaturatingFixedLagSmoother<double, 5, false>>();
  ASSERT_EQ(a->configure(cfg, sc), kStatusOk);
  ASSERT_EQ(b->configure(cfg, sc), kStatusOk);
  for (const auto& q : s) {
    a->step(q);
    b->step(q);
    Estimate<double> ea;
    Estimate<double> eb;
    ASSERT_TRUE(a->estimate_at_lag(0, &ea));
    ASSERT_TRUE(b->estimate_at_lag(0, &eb));
    EXPECT_NEAR(ea.state.beta_rad, eb.state.beta_rad, 1e-6);
    Eigen::Vector4d x;
    ASSERT_TRUE(a->state_at_lag(0, &x));
    EXPECT_EQ(x(0), ea.state.beta_rad);
    EXPECT_NEAR(x(2), 1.0, 1e-4);  // s_f
  }
}

// Adaptation recovers a stiffness the vehicle file has wrong: data from
// stiffness x0.8 (front) and x1.2 (rear), estimator told x1.
TEST(SaturatingSmoother, AdaptiveRecoversStiffnessScale) {
  auto truth = sedan_config();
  truth.vehicle.cornering_stiffness_front_npr *= 0.8;
  truth.vehicle.cornering_stiffness_rear_npr *= 1.2;
  SaturatingConfig<double> sc;
  sc.front_mu = 3.0;  // mostly linear range: both scales observable from transients
  sc.rear_mu = 3.0;
  sc.stiffness_walk = 1e-4;
  sc.stiffness_initial = 0.3;
  const auto s = saturating_drive(6000, SaturatingModel<double>::make(truth, sc));
  auto a = std::make_unique<SaturatingFixedLagSmoother<double, 5, true>>();
  ASSERT_EQ(a->configure(sedan_config(), sc), kStatusOk);
  for (const auto& q : s) ASSERT_TRUE(is_valid(a->step(q).status));
  Eigen::Vector4d x;  // [beta, r, s_f, s_r]
  ASSERT_TRUE(a->state_at_lag(0, &x));
  EXPECT_NEAR(x(2), 0.8, 0.05);
  EXPECT_NEAR(x(3), 1.2, 0.05);
}

TEST(SaturatingSmoother, BadInputLowSpeedAndConfig) {
  const auto cfg = sedan_config();
  SaturatingConfig<double> sc;
  SaturatingFixedLagSmoother<double, 5> nl;
  sc.gauss_newton_iterations = 9;
  EXPECT_EQ(nl.configure(cfg, sc), kStatusInvalidConfig);
  EXPECT_STREQ(nl.check().bad_field, "gauss_newton_iterations");
  sc.gauss_newton_iterations = 3;
  sc.front_mu = -1;
  EXPECT_EQ(nl.configure(cfg, sc), kStatusInvalidConfig);
  EXPECT_STREQ(nl.check().bad_field, "front_mu");
  sc.front_mu = 1;
  ASSERT_EQ(nl.configure(cfg, sc), kStatusOk);
  // Low speed: the kinematic beta of every estimator.
  Sample<double> slow{1.0, 0.1, 0.5, 0.05};
  const auto o = nl.step(slow);
  EXPECT_TRUE(o.status & kStatusLowSpeed);
  Estimate<double> e;
  ASSERT_TRUE(nl.estimate_at_lag(0, &e));
  const auto mc = ModelConstants<double>::make(cfg.vehicle, cfg.sample_period_s);
  EXPECT_DOUBLE_EQ(e.state.beta_rad, kinematic_beta(mc, 0.1));
  EXPECT_DOUBLE_EQ(e.state.yaw_rate_radps, 0.05);
  // NaN and out-of-range inputs: flagged, output stays finite.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 300; ++k) {
    Sample<double> q{20.0, 0.05, 9.0, 0.3};
    if (k % 7 == 3) q.lateral_accel_mps2 = nan;
    if (k % 11 == 5) q.yaw_rate_radps = 1e9;
    if (k % 13 == 2) q.steering_angle_rad = nan;
    if (k % 17 == 1) q.speed_mps = nan;
    const auto out = nl.step(q);
    ASSERT_TRUE(nl.estimate_at_lag(0, &e));
    EXPECT_TRUE(std::isfinite(e.state.beta_rad)) << k;
    EXPECT_TRUE(std::isfinite(e.beta_sigma_rad)) << k;
    if (k % 7 == 3) {
      EXPECT_TRUE(out.status & kStatusLateralAccelRejected);
    }
  }
}

}  // namespace
