// The bare-metal images' configuration (firmware/baremetal/replay.hpp replay_config) against the
// host's for the same vehicle file: the values of sideslip-ecu and `estimate --log`
// (tools/host/vehicle_file.hpp), bit for bit, in float and double. The build generates the
// calibration header from a vehicle file with a [monitor] table, built twice: with the band and
// road_mu (monitor_vehicle.toml) and with road_mu only (monitor_road_mu_only.toml, the band's
// keys absent: the core's defaults on both sides), and a third time from a file with a [blend]
// table (saturating_tables_vehicle.toml), which the blend image refuses: its options
// (replay_blend_options) are the host's for the other two files, and there is none for it.
#include <gtest/gtest.h>

#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"
#include "replay.hpp"

#if !defined(SIDESLIP_MONITOR_VEHICLE) || !defined(SIDESLIP_FIXTURE_HAS_BAND) || \
    !defined(SIDESLIP_FIXTURE_HAS_SATURATING_TABLES)
#error "SIDESLIP_MONITOR_VEHICLE and the SIDESLIP_FIXTURE_ flags must be defined (CMakeLists.txt)"
#endif

namespace {

namespace h = sideslip::host;
namespace core = sideslip::core;

template <typename Scalar>
void expect_image_config_is_the_hosts() {
  const h::VehicleFile v = h::load_vehicle_file(SIDESLIP_MONITOR_VEHICLE);
  const sideslip::firmware::EcuConfig<Scalar> got = sideslip::baremetal::replay_config<Scalar>();
  // The host: the file's estimator settings and its [monitor] keys on the monitor's defaults.
  const core::EstimatorConfig<Scalar> want = h::estimator_config_as<Scalar>(v.estimator);
  core::ConsistencyMonitorConfig<Scalar> want_monitor{};
  h::apply_file_model_band(v, &want_monitor);
  const auto& gv = got.estimator.vehicle;
  const auto& wv = want.vehicle;
  EXPECT_EQ(gv.mass_kg, wv.mass_kg);
  EXPECT_EQ(gv.yaw_inertia_kgm2, wv.yaw_inertia_kgm2);
  EXPECT_EQ(gv.cog_to_front_axle_m, wv.cog_to_front_axle_m);
  EXPECT_EQ(gv.cog_to_rear_axle_m, wv.cog_to_rear_axle_m);
  EXPECT_EQ(gv.cornering_stiffness_front_npr, wv.cornering_stiffness_front_npr);
  EXPECT_EQ(gv.cornering_stiffness_rear_npr, wv.cornering_stiffness_rear_npr);
  EXPECT_EQ(gv.steering_ratio, wv.steering_ratio);
  const auto& gn = got.estimator.noise;
  const auto& wn = want.noise;
  EXPECT_EQ(gn.beta_dynamics_rad, wn.beta_dynamics_rad);
  EXPECT_EQ(gn.yaw_rate_dynamics_radps, wn.yaw_rate_dynamics_radps);
  EXPECT_EQ(gn.yaw_rate_meas_radps, wn.yaw_rate_meas_radps);
  EXPECT_EQ(gn.lateral_accel_mps2, wn.lateral_accel_mps2);
  EXPECT_EQ(gn.initial_prior, wn.initial_prior);
  EXPECT_EQ(gn.window_prior, wn.window_prior);
  const auto& gl = got.estimator.limits;
  const auto& wl = want.limits;
  EXPECT_EQ(gl.min_speed_mps, wl.min_speed_mps);
  EXPECT_EQ(gl.max_speed_mps, wl.max_speed_mps);
  EXPECT_EQ(gl.max_steering_angle_rad, wl.max_steering_angle_rad);
  EXPECT_EQ(gl.max_lateral_accel_mps2, wl.max_lateral_accel_mps2);
  EXPECT_EQ(gl.max_yaw_rate_radps, wl.max_yaw_rate_radps);
  EXPECT_EQ(got.estimator.sample_period_s, want.sample_period_s);
  EXPECT_EQ(got.monitor.model_sigma_base_rad, want_monitor.model_sigma_base_rad);
  EXPECT_EQ(got.monitor.model_sigma_rear_slip_fraction,
            want_monitor.model_sigma_rear_slip_fraction);
  EXPECT_EQ(got.monitor.friction_mu, want_monitor.friction_mu);
  // The fixture's own values: the keys were carried (or, absent, left at the defaults).
  const core::ConsistencyMonitorConfig<Scalar> defaults{};
  EXPECT_EQ(got.monitor.friction_mu, static_cast<Scalar>(0.8));
  if (SIDESLIP_FIXTURE_HAS_BAND) {
    EXPECT_NE(got.monitor.model_sigma_base_rad, defaults.model_sigma_base_rad);
    EXPECT_NE(got.monitor.model_sigma_rear_slip_fraction, defaults.model_sigma_rear_slip_fraction);
  } else {
    EXPECT_EQ(got.monitor.model_sigma_base_rad, defaults.model_sigma_base_rad);
    EXPECT_EQ(got.monitor.model_sigma_rear_slip_fraction, defaults.model_sigma_rear_slip_fraction);
  }
  // The rest of the monitor is the core's (the files have no other [monitor] key).
  EXPECT_EQ(got.monitor.nis_window_samples, defaults.nis_window_samples);
  EXPECT_EQ(got.monitor.friction_utilisation, defaults.friction_utilisation);
}

// The blend image's options: refused for a file with [nonlinear], [tyre] or [blend]; otherwise
// the host's for the same file with a believed tyre mu 1 and 1 Gauss-Newton iteration (what
// `estimate --log --estimator blend --tyre-mu 1 --gn-iterations 1` runs): the [kalman] keys,
// the [monitor] band on both components' monitors, the blend's and the saturating smoother's
// settings.
template <typename Scalar>
void expect_blend_image_options_are_the_hosts() {
  sideslip::firmware::BlendEcuOptions<Scalar> got{};
  const bool ok = sideslip::baremetal::replay_blend_options<Scalar>(1, &got);
  if (SIDESLIP_FIXTURE_HAS_SATURATING_TABLES) {
    EXPECT_FALSE(ok);
    return;
  }
  ASSERT_TRUE(ok);
  const h::VehicleFile v = h::load_vehicle_file(SIDESLIP_MONITOR_VEHICLE);
  h::RunOptions o;
  o.kind = h::EstimatorKind::kBlend;
  o.saturating.tyre_mu = 1.0;
  o.saturating.gauss_newton_iterations = 1;
  const auto want = h::blend_options_for<Scalar>(v, h::with_file_settings(v, o));
  const auto& gk = got.kalman;
  const auto& wk = want.kalman;
  EXPECT_EQ(gk.process_noise, wk.process_noise);
  EXPECT_EQ(gk.steering_noise_rad, wk.steering_noise_rad);
  EXPECT_EQ(gk.beta_process_rad, wk.beta_process_rad);
  EXPECT_EQ(gk.yaw_rate_process_radps, wk.yaw_rate_process_radps);
  EXPECT_EQ(gk.lateral_accel_meas_mps2, wk.lateral_accel_meas_mps2);
  EXPECT_EQ(gk.yaw_rate_meas_radps, wk.yaw_rate_meas_radps);
  EXPECT_EQ(gk.initial_sigma, wk.initial_sigma);
  // monitor_vehicle.toml states 1.9, not the core's 2.3: the key was carried.
  if (SIDESLIP_FIXTURE_HAS_BAND) {
    EXPECT_EQ(gk.steering_noise_rad, static_cast<Scalar>(1.9));
  }
  EXPECT_EQ(got.kalman.monitor.model_sigma_base_rad, want.kalman.monitor.model_sigma_base_rad);
  EXPECT_EQ(got.kalman.monitor.model_sigma_rear_slip_fraction,
            want.kalman.monitor.model_sigma_rear_slip_fraction);
  EXPECT_EQ(got.saturating.monitor.model_sigma_base_rad,
            want.saturating.monitor.model_sigma_base_rad);
  EXPECT_EQ(got.saturating.monitor.model_sigma_rear_slip_fraction,
            want.saturating.monitor.model_sigma_rear_slip_fraction);
  EXPECT_EQ(got.saturating.front_mu, want.saturating.front_mu);
  EXPECT_EQ(got.saturating.rear_mu, want.saturating.rear_mu);
  EXPECT_EQ(got.saturating.front_mu, static_cast<Scalar>(1));
  EXPECT_EQ(got.saturating.gauss_newton_iterations, want.saturating.gauss_newton_iterations);
  EXPECT_EQ(got.blend.linear_weight, want.blend.linear_weight);
  EXPECT_EQ(got.blend.sigma_power, want.blend.sigma_power);
  EXPECT_EQ(got.blend.friction_margin, want.blend.friction_margin);
  EXPECT_EQ(got.saturating_window, want.saturating_window);
}

TEST(BareMetalConfig, BlendImageOptionsAreTheHostsOrRefusedFloat) {
  expect_blend_image_options_are_the_hosts<float>();
}

TEST(BareMetalConfig, BlendImageOptionsAreTheHostsOrRefusedDouble) {
  expect_blend_image_options_are_the_hosts<double>();
}

TEST(BareMetalConfig, VehicleFileMonitorKeysReachTheImageAsTheyReachSideslipEcuFloat) {
  expect_image_config_is_the_hosts<float>();
}

TEST(BareMetalConfig, VehicleFileMonitorKeysReachTheImageAsTheyReachSideslipEcuDouble) {
  expect_image_config_is_the_hosts<double>();
}

}  // namespace
