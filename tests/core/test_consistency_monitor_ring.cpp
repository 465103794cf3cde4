// The fixed-lag smoother's O(1) monitor ring (RunningConsistencyMonitor: fixed-point running
// sums) against the re-summing ConsistencyMonitor the Kalman filter runs: the same verdicts up
// to the stated quantisation, and sums that depend only on the window's contents (no drift).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "sideslip/core/consistency_monitor.hpp"

namespace {

using sideslip::core::ConsistencyMonitor;
using sideslip::core::ConsistencyMonitorConfig;
using sideslip::core::MonitorInput;
using sideslip::core::MonitorVerdict;
using sideslip::core::RunningConsistencyMonitor;

constexpr int kCap = 100;

// Deterministic inputs (a 64-bit LCG, not <random>'s distributions): a consistent stretch, a
// burst of large NIS, steps without measurements, a drifting beta, and non-finite NIS.
template <typename Scalar>
std::vector<MonitorInput<Scalar>> inputs(int n) {
  std::uint64_t state = 0x9e3779b97f4a7c15ULL;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  };
  std::vector<MonitorInput<Scalar>> v(static_cast<std::size_t>(n));
  double beta = 0.0;
  for (int k = 0; k < n; ++k) {
    MonitorInput<Scalar>& in = v[static_cast<std::size_t>(k)];
    const int phase = (k / 700) % 5;
    const double z0 = uniform() * 2.0 - 1.0;
    const double z1 = uniform() * 2.0 - 1.0;
    in.dof = phase == 2 && k % 3 == 0 ? 0 : (k % 4 == 0 ? 1 : 2);
    double nis = 3.0 * (z0 * z0 + z1 * z1);
    if (phase == 1) nis *= 40.0;                         // a mismatch
    if (phase == 3 && k % 700 == 350) nis = 1e7;         // beyond a cell's clamp
    if (phase == 4 && k % 131 == 0) nis = std::nan("");  // a non-finite NIS counts 0
    in.nis = in.dof == 0 ? Scalar(0) : static_cast<Scalar>(nis);
    beta += (phase == 4 ? 2e-3 : 1e-4) * z0;
    in.beta_rad = static_cast<Scalar>(beta);
    in.speed_mps = static_cast<Scalar>(5.0 + 30.0 * uniform());
    in.lateral_accel_mps2 = static_cast<Scalar>(8.0 * z1);
    in.yaw_rate_radps = static_cast<Scalar>(0.5 * z0);
    in.estimated_yaw_rate_radps = static_cast<Scalar>(0.5 * z0 + 0.01 * z1);
  }
  return v;
}

// |drift| - allowed of the drift gate over the window ending at step k, in double.
template <typename Scalar>
double drift_excess(const ConsistencyMonitorConfig<Scalar>& mc,
                    const std::vector<MonitorInput<Scalar>>& in, std::size_t k, double dt,
                    std::size_t first) {
  const std::size_t n = static_cast<std::size_t>(mc.nis_window_samples);
  const std::size_t oldest = std::max(k + 1 >= n ? k + 1 - n : 0, first);
  double kin = 0.0;
  double kin_abs = 0.0;
  double lateral = 0.0;
  for (std::size_t j = oldest + 1; j <= k; ++j) {
    const double ay_u = static_cast<double>(in[j].lateral_accel_mps2 / in[j].speed_mps);
    kin += dt * (ay_u - static_cast<double>(in[j].yaw_rate_radps));
    kin_abs += dt * std::fabs(ay_u);
    lateral += dt * ay_u;
  }
  const double drift = static_cast<double>(in[k].beta_rad - in[oldest].beta_rad) - kin;
  // Near lateral = 0 either fraction may apply: the larger one bounds both.
  const double fraction =
      std::fabs(lateral) <= 64.0 * kCap / 16777216.0
          ? std::max(mc.beta_drift_fraction, mc.beta_drift_fraction_outward)
          : (drift * lateral > 0.0 ? mc.beta_drift_fraction_outward : mc.beta_drift_fraction);
  return std::fabs(drift) - (static_cast<double>(mc.beta_drift_margin_rad) + fraction * kin_abs);
}

// Steps both rings through n inputs with a window of `window` cells (both reset every
// reset_every steps when > 0) and asserts equal verdicts up to the quantisation. Returns the
// steps whose verdicts agree; *clamped counts the windows holding a clamped cell.
template <typename Scalar>
int compare_with_resumming(int window, int n, int reset_every, int* clamped) {
  ConsistencyMonitorConfig<Scalar> mc;
  mc.nis_window_samples = window;
  const Scalar dt = Scalar(0.01);
  const Scalar lr = Scalar(1.4);
  ConsistencyMonitor<Scalar, kCap> resum;
  RunningConsistencyMonitor<Scalar, kCap> running;
  const auto in = inputs<Scalar>(n);
  // The running sums are off by at most half a unit per cell (NIS in 2^-8; the drift's two
  // increments in 2^-24 rad each); the re-summing form has its own rounding (a few eps of the
  // sum per cell).
  const double eps = static_cast<double>(std::numeric_limits<Scalar>::epsilon());
  const double nis_q = 0.5 * window / 256.0;
  const double rad_q = 2.0 * 0.5 * window / 16777216.0;
  int agreed = 0;
  int near_edge = 0;
  *clamped = 0;
  std::size_t first = 0;  // the last reset
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (reset_every > 0 && k > 0 && k % static_cast<std::size_t>(reset_every) == 0) {
      resum.reset();
      running.reset();
      first = k;
    }
    const MonitorVerdict<Scalar> a = resum.step(mc, in[k], dt, lr);
    const MonitorVerdict<Scalar> b = running.step(mc, in[k], dt, lr);
    EXPECT_EQ(a.nis_dof, b.nis_dof) << k;
    EXPECT_EQ(a.nis_bound, b.nis_bound) << k;
    const double nis_tol = nis_q + 4.0 * window * eps * static_cast<double>(a.nis_window);
    // A cell above the clamp (32,768 at 100 cells) is counted at the clamp: both flag.
    if (static_cast<double>(a.nis_window) > 32768.0) {
      ++*clamped;
      EXPECT_TRUE(a.mismatch && b.mismatch) << k;
      continue;
    }
    EXPECT_NEAR(a.nis_window, b.nis_window, nis_tol) << k;
    if (a.mismatch != b.mismatch) {
      // Only where a sum is within its quantisation of its bound: the NIS, or the drift
      // (recomputed here in double from the window's inputs).
      const bool nis_edge = std::fabs(static_cast<double>(a.nis_window - a.nis_bound)) <= nis_tol;
      const double drift_gap = drift_excess(mc, in, k, static_cast<double>(dt), first);
      EXPECT_TRUE(nis_edge || std::fabs(drift_gap) <= rad_q + 1e3 * eps) << k << " " << drift_gap;
      ++near_edge;
      continue;
    }
    ++agreed;
    if (a.mismatch) {
      const double f = static_cast<double>(a.sigma_floor_rad);
      EXPECT_NEAR(a.sigma_floor_rad, b.sigma_floor_rad, rad_q + 4.0 * window * eps * f) << k;
      const double i = static_cast<double>(a.sigma_inflation);
      EXPECT_NEAR(a.sigma_inflation, b.sigma_inflation,
                  i * (nis_tol / static_cast<double>(a.nis_window)))
          << k;
    }
  }
  std::printf(
      "running vs re-summing ring, window %d, reset every %d: %d of %zu verdicts equal, %d at a "
      "bound's edge, %d clamped\n",
      window, reset_every, agreed, in.size(), near_edge, *clamped);
  return agreed;
}

template <typename Scalar>
void compare_full_window() {
  int clamped = 0;
  EXPECT_GT(compare_with_resumming<Scalar>(kCap, 20000, 0, &clamped), 19000);  // all but clamped
  EXPECT_GT(clamped, 0);  // the clamp was exercised
}

TEST(RunningConsistencyMonitor, VerdictsEqualTheResummingMonitorWithinTheQuantisationDouble) {
  compare_full_window<double>();
}

TEST(RunningConsistencyMonitor, VerdictsEqualTheResummingMonitorWithinTheQuantisationFloat) {
  compare_full_window<float>();
}

// Integer sums do not drift: after 200,000 steps (large, clamped and non-finite NIS among them)
// the verdict is bit for bit the one of a fresh monitor that saw only the last window.
template <typename Scalar>
void no_drift() {
  ConsistencyMonitorConfig<Scalar> mc;
  mc.nis_window_samples = kCap;
  const Scalar dt = Scalar(0.01);
  const Scalar lr = Scalar(1.4);
  const auto in = inputs<Scalar>(200000);
  RunningConsistencyMonitor<Scalar, kCap> longrun;
  for (std::size_t k = 0; k + kCap < in.size(); ++k) (void)longrun.step(mc, in[k], dt, lr);
  RunningConsistencyMonitor<Scalar, kCap> fresh;
  for (std::size_t k = in.size() - kCap; k < in.size(); ++k) {
    const MonitorVerdict<Scalar> a = longrun.step(mc, in[k], dt, lr);
    const MonitorVerdict<Scalar> b = fresh.step(mc, in[k], dt, lr);
    if (k + 1 < in.size()) continue;  // fresh has a full window only at the end
    EXPECT_EQ(a.nis_window, b.nis_window);
    EXPECT_EQ(a.nis_dof, b.nis_dof);
    EXPECT_EQ(a.mismatch, b.mismatch);
    EXPECT_EQ(a.sigma_inflation, b.sigma_inflation);
    EXPECT_EQ(a.sigma_floor_rad, b.sigma_floor_rad);
  }
}

TEST(RunningConsistencyMonitor, SumsDependOnlyOnTheWindowDouble) {
  no_drift<double>();
}
TEST(RunningConsistencyMonitor, SumsDependOnlyOnTheWindowFloat) {
  no_drift<float>();
}

// Shorter configured windows than the capacity, and reset() every 1,234 steps, over inputs
// that cover every phase (zero-dof steps, large, clamped and NaN NIS, a drifting beta).
TEST(RunningConsistencyMonitor, ShorterWindowsAndResetMatchTheResummingMonitor) {
  for (const int window : {1, 2, 7, 50}) {
    int clamped = 0;
    const int agreed = compare_with_resumming<double>(window, 7000, 1234, &clamped);
    EXPECT_GT(agreed + clamped, 6900) << window;
  }
}

// The drift gate's outward side, by hand: beta held while the kinematic path moves. u = 20 m/s,
// a_y = 8 m/s^2 (a_y/u = 0.4 rad/s), r = 0.4 +- 0.04 rad/s, 100 samples at 10 ms: the integral
// of |a_y/u| over the 99 steps after the oldest is 0.396 rad and the drift 0 - 99 dt (a_y/u - r)
// = +-0.0396 rad. Outward (r > a_y/u, the excess with the turn's sign): allowed 0.02 + 0.03 x
// 0.396 = 0.0319, flagged; inward: allowed 0.02 + 0.1 x 0.396 = 0.0596, not flagged; outward with
// the outward fraction at 0.1 (the rule before it): not flagged either.
template <typename Monitor>
MonitorVerdict<double> held_beta_verdict(double r_radps, double outward_fraction) {
  ConsistencyMonitorConfig<double> mc;
  mc.beta_drift_fraction_outward = outward_fraction;
  Monitor m;
  MonitorVerdict<double> v;
  for (int k = 0; k < 100; ++k) {
    MonitorInput<double> in;
    in.nis = 0.0;
    in.dof = 2;
    in.beta_rad = 0.03;
    in.speed_mps = 20.0;
    in.lateral_accel_mps2 = 8.0;
    in.yaw_rate_radps = r_radps;
    in.estimated_yaw_rate_radps = r_radps;
    v = m.step(mc, in, 0.01, 1.4);
  }
  return v;
}

template <typename Monitor>
void outward_drift_by_hand() {
  const auto outward = held_beta_verdict<Monitor>(0.44, 0.03);
  EXPECT_TRUE(outward.mismatch);
  EXPECT_NEAR(outward.sigma_floor_rad, 0.0396, 1e-5);  // the floor is |drift|
  EXPECT_FALSE(held_beta_verdict<Monitor>(0.36, 0.03).mismatch);
  EXPECT_FALSE(held_beta_verdict<Monitor>(0.44, 0.1).mismatch);
}

TEST(ConsistencyMonitorDriftGate, OutwardExcessHasTheTighterFractionResumming) {
  outward_drift_by_hand<ConsistencyMonitor<double, kCap>>();
}

TEST(ConsistencyMonitorDriftGate, OutwardExcessHasTheTighterFractionRunning) {
  outward_drift_by_hand<RunningConsistencyMonitor<double, kCap>>();
}

}  // namespace
