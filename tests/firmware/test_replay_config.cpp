// The bare-metal images' configuration (firmware/baremetal/replay.hpp replay_config) against the
// host's for the same vehicle file: the values of sideslip-ecu and `estimate --log`
// (tools/host/vehicle_file.hpp), bit for bit, in float and double. The build generates the
// calibration header from tests/firmware/monitor_vehicle.toml, which has a [monitor] table: its
// model band and believed road friction must reach the image as they reach sideslip-ecu.
#include <gtest/gtest.h>

#include "host/vehicle_file.hpp"
#include "replay.hpp"

#ifndef SIDESLIP_MONITOR_VEHICLE
#error "SIDESLIP_MONITOR_VEHICLE (the vehicle file of the generated header) must be defined"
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
  EXPECT_EQ(got.estimator.vehicle.mass_kg, want.vehicle.mass_kg);
  EXPECT_EQ(got.estimator.vehicle.cornering_stiffness_rear_npr,
            want.vehicle.cornering_stiffness_rear_npr);
  EXPECT_EQ(got.estimator.noise.lateral_accel_mps2, want.noise.lateral_accel_mps2);
  EXPECT_EQ(got.monitor.model_sigma_base_rad, want_monitor.model_sigma_base_rad);
  EXPECT_EQ(got.monitor.model_sigma_rear_slip_fraction,
            want_monitor.model_sigma_rear_slip_fraction);
  EXPECT_EQ(got.monitor.friction_mu, want_monitor.friction_mu);
  // And the fixture's values are not the defaults: the keys were carried, not left alone.
  const core::ConsistencyMonitorConfig<Scalar> defaults{};
  EXPECT_EQ(got.monitor.friction_mu, static_cast<Scalar>(0.8));
  EXPECT_NE(got.monitor.model_sigma_base_rad, defaults.model_sigma_base_rad);
  EXPECT_NE(got.monitor.model_sigma_rear_slip_fraction, defaults.model_sigma_rear_slip_fraction);
  // The rest of the monitor is the core's (the file has no other [monitor] key).
  EXPECT_EQ(got.monitor.nis_window_samples, defaults.nis_window_samples);
  EXPECT_EQ(got.monitor.friction_utilisation, defaults.friction_utilisation);
}

TEST(BareMetalConfig, VehicleFileMonitorKeysReachTheImageAsTheyReachSideslipEcuFloat) {
  expect_image_config_is_the_hosts<float>();
}

TEST(BareMetalConfig, VehicleFileMonitorKeysReachTheImageAsTheyReachSideslipEcuDouble) {
  expect_image_config_is_the_hosts<double>();
}

}  // namespace
