// The consistency monitor's friction gate (core/consistency_monitor.hpp): a step whose |a_y|
// exceeds utilisation * mu * g, and the hold after it, is a model mismatch; off without a
// believed mu. Both rings (the re-summing one of batch, the running one of every stepped
// estimator) against hand-computed flags, float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"

namespace {

using sideslip::core::ConsistencyMonitor;
using sideslip::core::ConsistencyMonitorConfig;
using sideslip::core::MonitorInput;
using sideslip::core::MonitorVerdict;
using sideslip::core::RunningConsistencyMonitor;

// A step that passes every other rule: no NIS, beta 0 and a yaw rate equal to a_y / u (the
// kinematic rate of beta is 0, so the drift gate sees none; the rear slip is lr r / u, small).
template <typename Scalar>
MonitorInput<Scalar> quiet_step(double lateral_accel_mps2) {
  MonitorInput<Scalar> in;
  in.speed_mps = Scalar(20);
  in.lateral_accel_mps2 = static_cast<Scalar>(lateral_accel_mps2);
  in.yaw_rate_radps = in.lateral_accel_mps2 / in.speed_mps;
  in.estimated_yaw_rate_radps = Scalar(0);
  return in;
}

template <typename Scalar>
ConsistencyMonitorConfig<Scalar> gate_config() {
  ConsistencyMonitorConfig<Scalar> mc{};
  mc.friction_mu = Scalar(0.5);
  mc.friction_utilisation = Scalar(0.8);  // limit 0.8 * 0.5 * 9.80665 = 3.92266 m/s^2
  mc.friction_hold_samples = 3;
  return mc;
}

// a_y in m/s^2 and the flags by hand: over the limit at 3.95 and -4.0 (3.92 is below), then
// 3 steps of hold; the second excursion restarts the hold.
const std::vector<double> kAy = {1.0,  3.92, 3.95, 1.0, 1.0, 1.0, 1.0, 1.0,
                                 -4.0, 1.0,  4.5,  1.0, 1.0, 1.0, 1.0, 1.0};
const std::vector<bool> kFlag = {false, false, true, true, true, true, false, false,
                                 true,  true,  true, true, true, true, false, false};

template <typename Monitor, typename Scalar>
void expect_hand_flags() {
  const ConsistencyMonitorConfig<Scalar> mc = gate_config<Scalar>();
  ASSERT_FALSE(sideslip::core::validate(mc).bad_field);
  Monitor m;
  for (std::size_t k = 0; k < kAy.size(); ++k) {
    const MonitorVerdict<Scalar> v =
        m.step(mc, quiet_step<Scalar>(kAy[k]), Scalar(0.01), Scalar(1.4));
    EXPECT_EQ(v.mismatch, kFlag[k]) << "step " << k << ", a_y " << kAy[k];
    if (kFlag[k]) {
      EXPECT_GE(v.sigma_floor_rad, mc.mismatch_sigma_floor_rad) << "step " << k;
    } else {
      EXPECT_EQ(v.sigma_floor_rad, Scalar(0)) << "step " << k;
    }
  }
  // The same steps without a believed mu: nothing flagged, whatever a_y.
  ConsistencyMonitorConfig<Scalar> off = mc;
  off.friction_mu = Scalar(0);
  Monitor q;
  for (double ay : {1.0, 50.0, -50.0, 1.0}) {
    EXPECT_FALSE(q.step(off, quiet_step<Scalar>(ay), Scalar(0.01), Scalar(1.4)).mismatch) << ay;
  }
  // reset() ends a hold: over, then reset, then below.
  Monitor r;
  EXPECT_TRUE(r.step(mc, quiet_step<Scalar>(5.0), Scalar(0.01), Scalar(1.4)).mismatch);
  r.reset();
  EXPECT_FALSE(r.step(mc, quiet_step<Scalar>(1.0), Scalar(0.01), Scalar(1.4)).mismatch);
}

TEST(FrictionGate, HandFlagsResummingDouble) {
  expect_hand_flags<ConsistencyMonitor<double, 100>, double>();
}
TEST(FrictionGate, HandFlagsResummingFloat) {
  expect_hand_flags<ConsistencyMonitor<float, 100>, float>();
}
TEST(FrictionGate, HandFlagsRunningDouble) {
  expect_hand_flags<RunningConsistencyMonitor<double, 100>, double>();
}
TEST(FrictionGate, HandFlagsRunningFloat) {
  expect_hand_flags<RunningConsistencyMonitor<float, 100>, float>();
}

// A step without a valid a_y (rejected by the input gate: the monitor sees 0) neither ends nor
// counts down a hold, and starts none.
template <typename Monitor>
void expect_invalid_ay_keeps_the_hold() {
  const ConsistencyMonitorConfig<double> mc = gate_config<double>();  // hold 3
  Monitor m;
  auto step = [&](double ay, bool valid) {
    MonitorInput<double> in = quiet_step<double>(valid ? ay : 0.0);
    in.lateral_accel_valid = valid;
    return m.step(mc, in, 0.01, 1.4).mismatch;
  };
  EXPECT_FALSE(step(0.0, false));  // no hold: an invalid a_y alone flags nothing
  EXPECT_TRUE(step(5.0, true));    // over: hold 3
  EXPECT_TRUE(step(1.0, true));    // 2 left
  for (int k = 0; k < 20; ++k) EXPECT_TRUE(step(0.0, false)) << k;  // frozen
  EXPECT_TRUE(step(1.0, true));                                     // 1 left
  EXPECT_TRUE(step(1.0, true));                                     // 0 left
  EXPECT_FALSE(step(1.0, true));                                    // ended
}

TEST(FrictionGate, InvalidLateralAccelKeepsTheHoldResumming) {
  expect_invalid_ay_keeps_the_hold<ConsistencyMonitor<double, 100>>();
}
TEST(FrictionGate, InvalidLateralAccelKeepsTheHoldRunning) {
  expect_invalid_ay_keeps_the_hold<RunningConsistencyMonitor<double, 100>>();
}

TEST(FrictionGate, HoldZeroFlagsOnlyTheStepOver) {
  ConsistencyMonitorConfig<double> mc = gate_config<double>();
  mc.friction_hold_samples = 0;
  RunningConsistencyMonitor<double, 100> m;
  const std::vector<double> ay = {1.0, 4.0, 1.0, 4.0, 4.0, 1.0};
  const std::vector<bool> flag = {false, true, false, true, true, false};
  for (std::size_t k = 0; k < ay.size(); ++k) {
    EXPECT_EQ(m.step(mc, quiet_step<double>(ay[k]), 0.01, 1.4).mismatch, flag[k]) << k;
  }
}

TEST(FrictionGate, SettingsAreValidatedByName) {
  const auto bad = [](auto edit) {
    ConsistencyMonitorConfig<double> mc{};
    edit(&mc);
    const char* f = sideslip::core::validate(mc).bad_field;
    return f == nullptr ? std::string() : std::string(f);
  };
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = -0.1; }), "friction_mu");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = 3.5; }), "friction_mu");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = std::nan(""); }),
            "friction_mu");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_utilisation = 0.0; }),
            "friction_utilisation");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_hold_samples = -1; }),
            "friction_hold_samples");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = 0.01; }),
            "friction_mu");  // below any road's, and a value float could round to 0
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = 1.0; }), "");
  EXPECT_EQ(bad([](ConsistencyMonitorConfig<double>* m) { m->friction_mu = 0.0; }), "");
}

// The values chosen on the training seeds (docs/consistency-monitor.md): each estimator's
// config starts from its own, and the gate is off until a believed mu is given.
TEST(FrictionGate, EachEstimatorStartsFromItsTrainingChoiceWithTheGateOff) {
  const ConsistencyMonitorConfig<double> fgls{};
  const sideslip::core::KalmanConfig<double> kf{};
  const sideslip::core::SaturatingConfig<double> sat{};
  EXPECT_EQ(fgls.friction_mu, 0.0);
  EXPECT_EQ(kf.monitor.friction_mu, 0.0);
  EXPECT_EQ(sat.monitor.friction_mu, 0.0);
  EXPECT_EQ(fgls.friction_utilisation, 0.5);
  EXPECT_EQ(fgls.friction_hold_samples, 25);
  EXPECT_EQ(kf.monitor.friction_utilisation, 0.7);
  EXPECT_EQ(kf.monitor.friction_hold_samples, 25);
  EXPECT_EQ(sat.monitor.friction_utilisation, 0.5);
  EXPECT_EQ(sat.monitor.friction_hold_samples, 100);
  // The other rules are the shared defaults.
  EXPECT_EQ(kf.monitor.nis_z, fgls.nis_z);
  EXPECT_EQ(sat.monitor.model_sigma_rear_slip_fraction, fgls.model_sigma_rear_slip_fraction);
}

}  // namespace
