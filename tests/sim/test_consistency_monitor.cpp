// The saturating smoother's safety net (core/nonlinear_smoother.hpp, docs/consistency-monitor.md):
// Gauss-Newton step acceptance, divergence detection with the linear fallback, and the
// consistency monitor (windowed NIS, plausibility gate, sigma inflation), on simulated drives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
#include "host/simulator.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/core/batch_smoother.hpp"
#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/status.hpp"

namespace {

using sideslip::core::EstimatorConfig;
using sideslip::core::Sample;
using sideslip::core::SaturatingConfig;
using sideslip::core::SaturatingFixedLagSmoother;
using sideslip::core::Status;
using Smoother = SaturatingFixedLagSmoother<double, 5>;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

sideslip::host::VehicleFile vehicle(const char* rel) {
  return sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) / rel);
}

// The case of issue 12: a noise-fitted file claiming sigma_ay = 1e-5 m/s^2 (the other factor
// sigmas as a noise fit writes them for this car).
sideslip::host::VehicleFile noise_fitted_hatchback() {
  return vehicle("tests/sim/vehicles/test_hatchback_noise_fitted.toml");
}

sideslip::host::Dataset drive(const sideslip::host::VehicleFile& v, const char* manoeuvre) {
  sideslip::host::ManoeuvreSpec spec;
  spec.kind = sideslip::host::parse_manoeuvre(manoeuvre);
  return sideslip::host::simulate(v, spec).measured;
}

SaturatingConfig<double> saturating(const sideslip::host::VehicleFile& v, bool monitor) {
  SaturatingConfig<double> sc;
  sc.front_mu = v.tyre.front.mu;
  sc.rear_mu = v.tyre.rear.mu;
  sc.monitor.enabled = monitor;
  return sc;
}

struct MonitoredRun {
  std::vector<double> beta_rad;
  std::vector<double> sigma_rad;
  std::vector<Status> status;
};

// Lag-0 readout of every step.
MonitoredRun run(const sideslip::host::VehicleFile& v, const sideslip::host::Dataset& d,
                 const SaturatingConfig<double>& sc) {
  auto s = std::make_unique<Smoother>();
  EXPECT_EQ(s->configure(v.estimator, sc), sideslip::core::kStatusOk);
  MonitoredRun r;
  for (const Sample<double>& q : d.samples<double>()) {
    const auto out = s->step(q);
    sideslip::core::Estimate<double> e;
    EXPECT_TRUE(s->estimate_at_lag(0, &e));
    EXPECT_TRUE(std::isfinite(e.state.beta_rad));
    EXPECT_TRUE(std::isfinite(e.beta_sigma_rad));
    r.beta_rad.push_back(e.state.beta_rad);
    r.sigma_rad.push_back(e.beta_sigma_rad);
    r.status.push_back(out.status);
  }
  return r;
}

struct Counts {
  std::size_t wrong{0};          // |error| > 3 deg
  std::size_t wrong_usable{0};   // ... with a status that says usable
  std::size_t wrong_covered{0};  // ... within 2 sigma
  std::size_t mismatch{0};
  std::size_t diverged{0};
};

Counts count(const MonitoredRun& r, const std::vector<double>& truth) {
  Counts c;
  for (std::size_t k = 0; k < r.beta_rad.size(); ++k) {
    const double err = std::fabs(r.beta_rad[k] - truth[k]);
    if ((r.status[k] & sideslip::core::kStatusModelMismatch) != 0U) ++c.mismatch;
    if ((r.status[k] & sideslip::core::kStatusDiverged) != 0U) ++c.diverged;
    if (err <= 3.0 * kDeg) continue;
    ++c.wrong;
    if (sideslip::core::is_valid(r.status[k])) ++c.wrong_usable;
    if (err <= 2.0 * r.sigma_rad[k]) ++c.wrong_covered;
  }
  return c;
}

TEST(ConsistencyMonitor, DivergedAndMismatchBitsAreNotUsable) {
  EXPECT_FALSE(sideslip::core::is_valid(sideslip::core::kStatusModelMismatch));
  EXPECT_FALSE(sideslip::core::is_valid(sideslip::core::kStatusDiverged));
  EXPECT_EQ(sideslip::core::kStatusModelMismatch, 1U << 11U);
  EXPECT_EQ(sideslip::core::kStatusDiverged, 1U << 12U);
}

// Issue 12's failure: with sigma_ay = 1e-5 the smoother without the monitor runs off on the
// hatchback's ramp-steer circle and says usable; with it, no wrong sample is usable.
TEST(ConsistencyMonitor, NoiseFittedFileNeverConfidentlyWrong) {
  const auto v = noise_fitted_hatchback();
  const auto d = drive(v, "circle");
  const Counts off = count(run(v, d, saturating(v, false)), d.beta_true_rad);
  // The failure reproduces without the monitor (measured: 608 samples, all usable).
  EXPECT_GT(off.wrong, 100U);
  EXPECT_EQ(off.wrong_usable, off.wrong);

  const MonitoredRun on_run = run(v, d, saturating(v, true));
  const Counts on = count(on_run, d.beta_true_rad);
  EXPECT_EQ(on.wrong_usable, 0U);
  EXPECT_GE(on.diverged, 1U);  // the run-off is detected and the window restarted
  EXPECT_GT(on.mismatch, 0U);
  // Where it is wrong, the inflated band covers the error on most samples (measured: all 243).
  ASSERT_GT(on.wrong, 0U);
  EXPECT_GE(static_cast<double>(on.wrong_covered) / static_cast<double>(on.wrong), 0.8)
      << on.wrong_covered << " of " << on.wrong;
  std::printf(
      "noise-fitted hatchback circle: monitor off: %zu samples > 3 deg, %zu usable; on: %zu > 3 "
      "deg, %zu usable, %zu within 2 sigma; %zu diverged, %zu mismatch of %zu steps\n",
      off.wrong, off.wrong_usable, on.wrong, on.wrong_usable, on.wrong_covered, on.diverged,
      on.mismatch, on_run.status.size());
}

// Half the squared whitened residuals of the window, from the factor functions and the
// smoother's prior (force-error terms off, so the sigmas are the constant ones).
double independent_cost(const Smoother& s, const EstimatorConfig<double>& cfg,
                        const SaturatingConfig<double>& sc, const std::vector<Sample<double>>& in,
                        std::size_t last, std::size_t n) {
  const auto model = sideslip::core::SaturatingModel<double>::make(cfg, sc);
  sideslip::core::SaturatingNoise<double> noise{};
  noise.beta_dynamics_rad = cfg.noise.beta_dynamics_rad;
  noise.yaw_rate_dynamics_radps = cfg.noise.yaw_rate_dynamics_radps;
  noise.stiffness_walk = sc.stiffness_walk;
  noise.yaw_rate_meas_radps = cfg.noise.yaw_rate_meas_radps;
  noise.lateral_accel_mps2 = cfg.noise.lateral_accel_mps2;
  const Eigen::Vector2d d0 = s.window_state(0) - s.prior_point();
  double c = 0.5 * d0.dot(s.prior_information() * d0) - s.prior_rhs().dot(d0);
  for (std::size_t b = 0; b < n; ++b) {
    const Sample<double>& q = in[last + 1 - n + b];
    const Eigen::Vector2d& x = s.window_state(b);
    const double ey = (q.yaw_rate_radps - x(1)) / noise.yaw_rate_meas_radps;
    double ea = 0;
    sideslip::core::saturating_lateral_accel_factor<double, 2>(
        model, x, q.lateral_accel_mps2, q.speed_mps, q.steering_angle_rad, noise.lateral_accel_mps2,
        &ea, nullptr);
    Eigen::Vector2d ed;
    sideslip::core::saturating_dynamics_factor<double, 2>(model, noise, x, s.window_state(b + 1),
                                                          q.speed_mps, q.steering_angle_rad, &ed,
                                                          nullptr, nullptr);
    c += 0.5 * (ey * ey + ea * ea + ed.squaredNorm());
  }
  return c;
}

// Every accepted Gauss-Newton step lowers the window cost (to rounding), the reported cost is
// the cost an independent evaluation finds, and the line search is exercised on this drive.
TEST(ConsistencyMonitor, EveryAcceptedGaussNewtonStepLowersTheCost) {
  const auto v = noise_fitted_hatchback();
  const auto d = drive(v, "circle");
  const auto samples = d.samples<double>();
  SaturatingConfig<double> sc = saturating(v, true);
  sc.gauss_newton_iterations = 8;
  auto s = std::make_unique<Smoother>();
  ASSERT_EQ(s->configure(v.estimator, sc), sideslip::core::kStatusOk);
  std::size_t halvings = 0;
  std::size_t checked = 0;
  std::size_t since_restart = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto out = s->step(samples[k]);
    since_restart = (out.status & sideslip::core::kStatusRestarted) != 0U ? 1 : since_restart + 1;
    if (out.window_samples == 0) continue;
    for (int i = 0; i < out.accepted_steps; ++i) {
      const double slack = 64.0 * 2.220446049250313e-16 * std::fmax(std::fabs(out.cost[i]), 1.0);
      ASSERT_LE(out.cost[i + 1], out.cost[i] + slack) << "step " << k << " iteration " << i;
    }
    halvings += static_cast<std::size_t>(out.halvings);
    // The saturating model in use and every window sample fused since the last restart.
    if (s->model().in_linear_fallback() || since_restart < out.window_samples) continue;
    const double ref = independent_cost(*s, v.estimator, sc, samples, k, out.window_samples);
    ASSERT_NEAR(out.cost[out.accepted_steps], ref, 1e-9 * std::fmax(std::fabs(ref), 1.0))
        << "step " << k;
    ++checked;
  }
  std::printf("step acceptance: %zu steps checked against the independent cost, %zu halvings\n",
              checked, halvings);
  EXPECT_GT(checked, samples.size() / 2);
  EXPECT_GT(halvings, 0U);  // steps were shortened: the acceptance test is not vacuous
}

// The demo sedan as the CLI runs `--estimator nonlinear --lag 0` (its [nonlinear] settings), on
// the scored seed-1 drives (the monitor's thresholds were chosen on the seed-2 drives and the
// Stanford first half): with the nominal file the mismatch bit never fires (measured 0 of
// 12705 samples); with the stiffness x 0.3 the estimate is wrong by up to 15 deg, the monitor
// fires on most samples, sigma is inflated there, and almost no wrong sample stays usable
// (measured 26 of 6865, all on the lap: a stiffness error inside the physical range leaves r
// and a_y consistent, so no monitor on them can see it; docs/consistency-monitor.md).
TEST(ConsistencyMonitor, RareOnNominalFileFiresOnWrongStiffness) {
  const auto nominal = vehicle("vehicles/demo_sedan.toml");
  auto wrong = nominal;
  wrong.estimator.vehicle.cornering_stiffness_front_npr *= 0.3;
  wrong.estimator.vehicle.cornering_stiffness_rear_npr *= 0.3;
  const auto opt = sideslip::host::saturating_run(nominal, false, 0);
  std::size_t samples = 0;
  std::size_t nominal_mismatch = 0;
  std::size_t wrong_mismatch = 0;
  std::size_t wrong_big = 0;
  std::size_t wrong_big_usable = 0;
  for (const char* m : {"circle", "step-steer", "sine-dwell", "lane-change", "lap"}) {
    const auto d = drive(nominal, m);
    for (const bool bad_file : {false, true}) {
      const auto v = sideslip::host::saturating_vehicle(bad_file ? wrong : nominal);
      const auto rows = sideslip::host::run_estimator(v, d.samples<double>(), opt);
      MonitoredRun r;
      for (const auto& row : rows) {
        r.beta_rad.push_back(row.beta_rad);
        r.sigma_rad.push_back(row.beta_sigma_rad);
        r.status.push_back(row.status);
      }
      const Counts c = count(r, d.beta_true_rad);
      if (!bad_file) {
        samples += rows.size();
        nominal_mismatch += c.mismatch;
        EXPECT_EQ(c.wrong, 0U) << m;
        continue;
      }
      wrong_mismatch += c.mismatch;
      wrong_big += c.wrong;
      wrong_big_usable += c.wrong_usable;
      // Sigma is inflated where the bit is set: above the model's own band.
      double flagged = 0;
      double clean = 0;
      std::size_t nf = 0;
      std::size_t nc = 0;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        if ((r.status[k] & sideslip::core::kStatusModelMismatch) != 0U) {
          flagged += r.sigma_rad[k];
          ++nf;
        } else {
          clean += r.sigma_rad[k];
          ++nc;
        }
      }
      ASSERT_GT(nf, 0U) << m;
      if (nc > 0) {
        EXPECT_GT(flagged / static_cast<double>(nf), 2.0 * clean / static_cast<double>(nc)) << m;
      }
    }
  }
  std::printf(
      "demo sedan seed 1, 5 drives, %zu samples: nominal file: %zu mismatch; stiffness x 0.3: "
      "%zu mismatch, %zu samples > 3 deg, %zu of them usable\n",
      samples, nominal_mismatch, wrong_mismatch, wrong_big, wrong_big_usable);
  EXPECT_EQ(nominal_mismatch, 0U);
  EXPECT_GT(static_cast<double>(wrong_mismatch) / static_cast<double>(samples), 0.5);
  EXPECT_GT(wrong_big, 1000U);
  EXPECT_LT(static_cast<double>(wrong_big_usable) / static_cast<double>(wrong_big), 0.01)
      << wrong_big_usable << " of " << wrong_big;
}

// Runs an estimator plain and with its monitor over the demo sedan's five drives, nominal file
// and stiffness x 0.3, and asserts what a monitor must do: beta is the plain run's bit for bit,
// sigma never narrower, the status differs by the mismatch bit only; the nominal file is never
// flagged; on the wrong file most wrong samples lose their usable status and sigma widens where
// it flags. step_pair(file, sample, &plain, &monitored) steps both estimators once.
template <typename Make>
void expect_flags_wrong_stiffness_without_moving_beta(const char* name, Make make_pair) {
  const auto nominal = vehicle("vehicles/demo_sedan.toml");
  auto wrong = nominal;
  wrong.estimator.vehicle.cornering_stiffness_front_npr *= 0.3;
  wrong.estimator.vehicle.cornering_stiffness_rear_npr *= 0.3;
  std::size_t samples = 0;
  std::size_t nominal_mismatch = 0;
  std::size_t wrong_mismatch = 0;
  Counts plain_total;
  Counts monitored_total;
  double flagged_sigma = 0;
  double clean_sigma = 0;
  std::size_t nf = 0;
  std::size_t nc = 0;
  for (const char* m : {"circle", "step-steer", "sine-dwell", "lane-change", "lap"}) {
    const auto d = drive(nominal, m);
    for (const bool bad_file : {false, true}) {
      auto step_pair = make_pair(bad_file ? wrong : nominal);
      MonitoredRun rp;
      MonitoredRun rm;
      for (const Sample<double>& q : d.samples<double>()) {
        sideslip::core::Estimate<double> a;
        sideslip::core::Estimate<double> b;
        Status sa = 0;
        Status sb = 0;
        step_pair(q, &a, &sa, &b, &sb);
        ASSERT_EQ(a.state.beta_rad, b.state.beta_rad);
        ASSERT_GE(b.beta_sigma_rad, a.beta_sigma_rad);
        ASSERT_EQ(sb & ~sideslip::core::kStatusModelMismatch, sa);
        rp.beta_rad.push_back(a.state.beta_rad);
        rp.sigma_rad.push_back(a.beta_sigma_rad);
        rp.status.push_back(sa);
        rm.beta_rad.push_back(b.state.beta_rad);
        rm.sigma_rad.push_back(b.beta_sigma_rad);
        rm.status.push_back(sb);
      }
      const Counts cm = count(rm, d.beta_true_rad);
      if (!bad_file) {
        samples += rm.beta_rad.size();
        nominal_mismatch += cm.mismatch;
        continue;
      }
      const Counts cp = count(rp, d.beta_true_rad);
      EXPECT_EQ(cp.mismatch, 0U);  // the plain estimator never sets the bit
      wrong_mismatch += cm.mismatch;
      plain_total.wrong += cp.wrong;
      plain_total.wrong_usable += cp.wrong_usable;
      monitored_total.wrong_usable += cm.wrong_usable;
      for (std::size_t k = 0; k < rm.status.size(); ++k) {
        if ((rm.status[k] & sideslip::core::kStatusModelMismatch) != 0U) {
          flagged_sigma += rm.sigma_rad[k];
          ++nf;
        } else {
          clean_sigma += rm.sigma_rad[k];
          ++nc;
        }
      }
    }
  }
  std::printf(
      "%s, demo sedan seed 1, 5 drives, %zu samples: nominal file %zu mismatch; stiffness x 0.3: "
      "%zu mismatch, %zu samples > 3 deg, usable %zu (plain) -> %zu (monitored)\n",
      name, samples, nominal_mismatch, wrong_mismatch, plain_total.wrong, plain_total.wrong_usable,
      monitored_total.wrong_usable);
  ASSERT_GT(plain_total.wrong, 0U);  // the wrong file does make the estimator wrong
  EXPECT_EQ(plain_total.wrong_usable, plain_total.wrong);
  EXPECT_LT(2 * monitored_total.wrong_usable, plain_total.wrong_usable);
  EXPECT_EQ(nominal_mismatch, 0U);
  EXPECT_GT(wrong_mismatch, 0U);
  ASSERT_GT(nf, 0U);
  ASSERT_GT(nc, 0U);
  EXPECT_GT(flagged_sigma / static_cast<double>(nf), 2.0 * clean_sigma / static_cast<double>(nc));
}

// The Kalman filter carries the same monitor (kalman_filter.hpp).
TEST(ConsistencyMonitor, KalmanFilterFlagsWrongStiffnessWithoutMovingBeta) {
  expect_flags_wrong_stiffness_without_moving_beta("KF", [](const sideslip::host::VehicleFile& v) {
    auto kc = v.kalman;
    kc.monitor.enabled = false;
    auto plain = std::make_shared<sideslip::core::LinearKalmanFilter<double>>();
    EXPECT_EQ(plain->configure(v.estimator, kc), sideslip::core::kStatusOk);
    kc.monitor.enabled = true;
    auto monitored = std::make_shared<sideslip::core::LinearKalmanFilter<double>>();
    EXPECT_EQ(monitored->configure(v.estimator, kc), sideslip::core::kStatusOk);
    return [plain, monitored](const Sample<double>& q, sideslip::core::Estimate<double>* a,
                              Status* sa, sideslip::core::Estimate<double>* b, Status* sb) {
      const auto oa = plain->step(q);
      const auto ob = monitored->step(q);
      *a = oa.estimate;
      *sa = oa.status;
      *b = ob.estimate;
      *sb = ob.status;
    };
  });
}

// And the linear fixed-lag smoother, fgls (fixed_lag_smoother.hpp), marginal, lag 0: the
// monitored window (the ECU's) against the one without the monitor's ring.
TEST(ConsistencyMonitor, FixedLagSmootherFlagsWrongStiffnessWithoutMovingBeta) {
  expect_flags_wrong_stiffness_without_moving_beta(
      "fgls", [](const sideslip::host::VehicleFile& v) {
        auto cfg = v.estimator;
        cfg.prior_mode = sideslip::core::PriorMode::kMarginal;
        auto plain = std::make_shared<sideslip::core::FixedLagSmootherWithoutMonitor<double, 5>>();
        EXPECT_EQ(plain->configure(cfg), sideslip::core::kStatusOk);
        auto monitored = std::make_shared<sideslip::core::FixedLagSmoother<double, 5>>();
        EXPECT_EQ(monitored->configure(cfg), sideslip::core::kStatusOk);
        return [plain, monitored](const Sample<double>& q, sideslip::core::Estimate<double>* a,
                                  Status* sa, sideslip::core::Estimate<double>* b, Status* sb) {
          *sa = plain->step(q).status;
          *sb = monitored->step(q).status;
          EXPECT_TRUE(plain->estimate_at_lag(0, a));
          EXPECT_TRUE(monitored->estimate_at_lag(0, b));
        };
      });
}

// Batch carries it too (BatchSmoother::monitor, run by `estimate --estimator batch`), on its
// post-fit residuals: the same demo-sedan drives, nominal and stiffness x 0.3.
TEST(ConsistencyMonitor, BatchFlagsWrongStiffnessWithoutMovingBeta) {
  const auto nominal = vehicle("vehicles/demo_sedan.toml");
  auto wrong = nominal;
  wrong.estimator.vehicle.cornering_stiffness_front_npr *= 0.3;
  wrong.estimator.vehicle.cornering_stiffness_rear_npr *= 0.3;
  std::size_t nominal_mismatch = 0;
  std::size_t wrong_mismatch = 0;
  std::size_t wrong_big = 0;
  std::size_t plain_usable = 0;
  std::size_t monitored_usable = 0;
  for (const char* m : {"circle", "step-steer", "sine-dwell", "lane-change", "lap"}) {
    const auto d = drive(nominal, m);
    const auto samples = d.samples<double>();
    for (const bool bad_file : {false, true}) {
      const auto& v = bad_file ? wrong : nominal;
      sideslip::core::BatchSmoother<double> batch;
      ASSERT_EQ(batch.configure(v.estimator), sideslip::core::kStatusOk);
      const std::size_t n = samples.size();
      std::vector<sideslip::core::BatchCell<double>> cells(n);
      std::vector<sideslip::core::Estimate<double>> plain(n);
      std::vector<Status> plain_status(n);
      batch.solve(samples.data(), n, cells.data(), n, plain.data(), plain_status.data());
      std::vector<sideslip::core::Estimate<double>> est = plain;
      std::vector<Status> status = plain_status;
      std::size_t next = 0;
      batch.monitor([&]() { return samples[next++]; }, n,
                    sideslip::core::ConsistencyMonitorConfig<double>{}, est.data(), status.data());
      ASSERT_EQ(next, n);
      MonitoredRun rp;
      MonitoredRun rm;
      for (std::size_t k = 0; k < n; ++k) {
        ASSERT_EQ(est[k].state.beta_rad, plain[k].state.beta_rad) << k;
        ASSERT_GE(est[k].beta_sigma_rad, plain[k].beta_sigma_rad) << k;
        ASSERT_EQ(status[k] & ~sideslip::core::kStatusModelMismatch, plain_status[k]) << k;
        rp.beta_rad.push_back(plain[k].state.beta_rad);
        rp.sigma_rad.push_back(plain[k].beta_sigma_rad);
        rp.status.push_back(plain_status[k]);
        rm.beta_rad.push_back(est[k].state.beta_rad);
        rm.sigma_rad.push_back(est[k].beta_sigma_rad);
        rm.status.push_back(status[k]);
      }
      const Counts cm = count(rm, d.beta_true_rad);
      if (!bad_file) {
        nominal_mismatch += cm.mismatch;
        continue;
      }
      const Counts cp = count(rp, d.beta_true_rad);
      wrong_mismatch += cm.mismatch;
      wrong_big += cp.wrong;
      plain_usable += cp.wrong_usable;
      monitored_usable += cm.wrong_usable;
    }
  }
  std::printf(
      "batch, demo sedan seed 1, 5 drives: nominal file %zu mismatch; stiffness x 0.3: %zu "
      "mismatch, %zu samples > 3 deg, usable %zu (unmonitored) -> %zu (monitored)\n",
      nominal_mismatch, wrong_mismatch, wrong_big, plain_usable, monitored_usable);
  ASSERT_GT(wrong_big, 0U);
  EXPECT_EQ(plain_usable, wrong_big);
  EXPECT_LT(2 * monitored_usable, plain_usable);
  EXPECT_EQ(nominal_mismatch, 0U);
  EXPECT_GT(wrong_mismatch, 0U);
}

}  // namespace
