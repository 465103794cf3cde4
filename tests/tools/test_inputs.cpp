// Bad input to the host tools: every error names the file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"

namespace {

namespace fs = std::filesystem;
using sideslip::host::InputError;

const char* kGoodVehicle = R"(name = "test"
[vehicle]
mass_kg = 982
yaw_inertia_kgm2 = 1605.4
cog_to_front_axle_m = 1.33
cog_to_rear_axle_m = 1.07
cornering_stiffness_front_npr = 70000.0
cornering_stiffness_rear_npr = 120000.0
steering_ratio = 13.529
)";

std::string error_of(const std::string& toml) {
  try {
    sideslip::host::parse_vehicle_toml(toml, "car.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VehicleFile, ParsesAndRoundTrips) {
  const auto v = sideslip::host::parse_vehicle_toml(kGoodVehicle, "car.toml");
  EXPECT_DOUBLE_EQ(v.estimator.vehicle.mass_kg, 982.0);
  EXPECT_DOUBLE_EQ(v.estimator.vehicle.steering_ratio, 13.529);
  EXPECT_DOUBLE_EQ(v.estimator.noise.lateral_accel_mps2, 7.0);  // default
  const auto again = sideslip::host::parse_vehicle_toml(sideslip::host::to_toml(v), "rt.toml");
  EXPECT_EQ(sideslip::host::to_toml(again), sideslip::host::to_toml(v));
}

TEST(VehicleFile, ShippedFerrariFileLoads) {
  const auto v = sideslip::host::load_vehicle_file(fs::path(SIDESLIP_SOURCE_DIR) /
                                                   "vehicles/ferrari_250lm.toml");
  EXPECT_DOUBLE_EQ(v.estimator.vehicle.cornering_stiffness_front_npr, 70000.0);
  EXPECT_DOUBLE_EQ(v.kalman.steering_noise_rad, 2.3);
}

TEST(VehicleFile, UnknownKeyIsNamedWithLine) {
  std::string t = kGoodVehicle;
  t += "masss_kg = 3\n";
  EXPECT_EQ(error_of(t), "car.toml:10: unknown key 'vehicle.masss_kg'");
}

TEST(VehicleFile, MissingKeyIsNamed) {
  std::string t = kGoodVehicle;
  t.replace(t.find("mass_kg = 982\n"), 14, "");
  EXPECT_NE(error_of(t).find("missing key 'vehicle.mass_kg'"), std::string::npos) << error_of(t);
}

TEST(VehicleFile, WrongTypeIsNamed) {
  std::string t = kGoodVehicle;
  t.replace(t.find("mass_kg = 982"), 13, "mass_kg = \"heavy\"");
  EXPECT_EQ(error_of(t), "car.toml:3: key 'vehicle.mass_kg' must be a number");
}

TEST(VehicleFile, NonPhysicalValueIsNamed) {
  std::string t = kGoodVehicle;
  t.replace(t.find("cornering_stiffness_rear_npr = 120000.0"), 39,
            "cornering_stiffness_rear_npr = -5.0");
  EXPECT_EQ(error_of(t),
            "car.toml:8: key 'vehicle.cornering_stiffness_rear_npr' must be in [500, 5e6] N/rad");
  std::string n = kGoodVehicle;
  n += "[factor_noise]\nlateral_accel_mps2 = 0.0\n";
  EXPECT_EQ(error_of(n),
            "car.toml:11: key 'factor_noise.lateral_accel_mps2' sigma must be in [1e-9, 1e8)");
}

// Values that pass "> 0" but that no car has: each refused with its line (issue 12: "a
// non-physical vehicle file stays an error naming file, line and key").
TEST(VehicleFile, TinyAndHugeValuesAreNamedWithLine) {
  const struct {
    const char* from;
    const char* to;
    const char* error;
  } cases[] = {
      {"mass_kg = 982", "mass_kg = 1e-300",
       "car.toml:3: key 'vehicle.mass_kg' must be in [50, 60000] kg"},
      {"mass_kg = 982", "mass_kg = 49.9",
       "car.toml:3: key 'vehicle.mass_kg' must be in [50, 60000] kg"},
      {"yaw_inertia_kgm2 = 1605.4", "yaw_inertia_kgm2 = 1e-300",
       "car.toml:4: key 'vehicle.yaw_inertia_kgm2' must be in [5, 1e6] kg*m^2"},
      {"cog_to_rear_axle_m = 1.07", "cog_to_rear_axle_m = 1e-300",
       "car.toml:6: key 'vehicle.cog_to_rear_axle_m' must be in [0.05, 10] m"},
      {"cornering_stiffness_front_npr = 70000.0", "cornering_stiffness_front_npr = 499",
       "car.toml:7: key 'vehicle.cornering_stiffness_front_npr' must be in [500, 5e6] N/rad"},
      {"steering_ratio = 13.529", "steering_ratio = 0.4",
       "car.toml:9: key 'vehicle.steering_ratio' must be in [0.5, 100]"},
  };
  for (const auto& c : cases) {
    std::string t = kGoodVehicle;
    t.replace(t.find(c.from), std::string(c.from).size(), c.to);
    EXPECT_EQ(error_of(t), c.error) << c.to;
  }
  // The bounds themselves are physical: a kart-sized car at the lower ends loads.
  std::string kart = kGoodVehicle;
  kart.replace(kart.find("mass_kg = 982"), 13, "mass_kg = 50");
  EXPECT_EQ(error_of(kart), "");
  std::string s = kGoodVehicle;
  s += "[factor_noise]\nbeta_dynamics_rad = 1e-300\n";
  EXPECT_EQ(error_of(s),
            "car.toml:11: key 'factor_noise.beta_dynamics_rad' sigma must be in [1e-9, 1e8)");
  std::string k = kGoodVehicle;
  k += "[kalman]\ninitial_sigma = 1e300\n";
  EXPECT_EQ(error_of(k), "car.toml:11: key 'kalman.initial_sigma' must be in [1e-9, 1e8)");
  std::string lim = kGoodVehicle;
  lim += "[limits]\nmin_speed_mps = 5\nmax_speed_mps = 4\n";
  EXPECT_EQ(error_of(lim),
            "car.toml:12: key 'limits.max_speed_mps' must be finite and > min_speed_mps");
  std::string period = "sample_period_s = 2\n";
  period += kGoodVehicle;
  EXPECT_EQ(error_of(period), "car.toml:1: key 'sample_period_s' must be in [0.001, 1] s");
  // Below 1 ms the ECU's whole-microsecond cycle became 0 (rejected as if --lag were wrong).
  std::string tiny = "sample_period_s = 1e-9\n";
  tiny += kGoodVehicle;
  EXPECT_EQ(error_of(tiny), "car.toml:1: key 'sample_period_s' must be in [0.001, 1] s");
}

// A name with a quote, a backslash, a newline or a control character is written escaped: it
// was written bare, and the file calibrate wrote did not parse.
TEST(VehicleFile, NameRoundTripsThroughToToml) {
  sideslip::host::VehicleFile v = sideslip::host::parse_vehicle_toml(kGoodVehicle, "car.toml");
  v.name = "a \"quoted\" C:\\path\nsecond line\tand \x01";
  const sideslip::host::VehicleFile back =
      sideslip::host::parse_vehicle_toml(sideslip::host::to_toml(v), "out.toml");
  EXPECT_EQ(back.name, v.name);
}

TEST(VehicleFile, SyntaxErrorHasLineAndColumn) {
  EXPECT_EQ(error_of("[vehicle]\nmass_kg = = 3\n").rfind("car.toml:2:", 0), 0U)
      << error_of("[vehicle]\nmass_kg = = 3\n");
}

class DatasetErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sideslip_ds_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : {"t.txt", "vx.txt", "ayCG.txt", "yawRate.txt", "delta.txt"}) {
      write(f, f == std::string("t.txt") ? "0.00\n0.01\n0.02\n" : "1.0\n2.0\n3.0\n");
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string error() {
    try {
      sideslip::host::load_dataset(dir_);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(DatasetErrors, GoodFolderLoads) {
  const auto d = sideslip::host::load_dataset(dir_);
  EXPECT_EQ(d.size(), 3U);
  EXPECT_FALSE(d.has_beta_true());
}

TEST_F(DatasetErrors, MissingFile) {
  fs::remove(dir_ / "ayCG.txt");
  EXPECT_EQ(error(), (dir_ / "ayCG.txt").string() + ":0: cannot open file");
}

TEST_F(DatasetErrors, NonNumericLine) {
  write("vx.txt", "1.0\nabc\n3.0\n");
  EXPECT_EQ(error(), (dir_ / "vx.txt").string() + ":2: expected one number, got 'abc'");
}

TEST_F(DatasetErrors, NaNLine) {
  write("yawRate.txt", "1.0\n2.0\nnan\n");
  EXPECT_EQ(error(), (dir_ / "yawRate.txt").string() + ":3: value 'nan' is not a finite number");
}

TEST_F(DatasetErrors, UnequalRowCounts) {
  write("delta.txt", "1.0\n2.0\n");
  EXPECT_EQ(error(), (dir_ / "delta.txt").string() +
                         ":3: has 2 rows but t.txt has 3 (files must align row by row)");
}

TEST_F(DatasetErrors, TimeMustIncrease) {
  write("t.txt", "0.0\n0.01\n0.01\n");
  EXPECT_EQ(error(), (dir_ / "t.txt").string() + ":3: time does not increase");
}

// A NUL once hid trailing garbage ("21.2\0junk" read as 21.2) and strtod read hex ("0x15"); a
// subnormal (1e-310) is a finite number, not an overflow.
TEST_F(DatasetErrors, NulAndHexAreRefusedSubnormalsAccepted) {
  write("vx.txt", std::string("1.0\n21.2\0junk\n3.0\n", 18));
  EXPECT_EQ(error(), (dir_ / "vx.txt").string() + ":2: expected one number, got '21.2'");
  write("vx.txt", "1.0\n0x15\n3.0\n");
  EXPECT_EQ(error(), (dir_ / "vx.txt").string() + ":2: expected one number, got '0x15'");
  write("vx.txt", "1.0\n1e-310\n3.0\n");
  EXPECT_EQ(error(), "");
  write("vx.txt", "1.0\n1e999\n3.0\n");
  EXPECT_EQ(error(), (dir_ / "vx.txt").string() + ":2: value '1e999' is not a finite number");
}

// Every estimator steps by the vehicle file's period: a gap or another rate is refused.
TEST_F(DatasetErrors, TimeStepMustBeTheSamplePeriod) {
  const auto check = [&](const std::string& t) {
    write("t.txt", t);
    try {
      sideslip::host::check_sample_period(sideslip::host::load_dataset(dir_), 0.01, dir_);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(check("0.00\n0.01\n0.02\n"), "");
  EXPECT_EQ(check("0.00\n0.014\n0.02\n"), "");  // jitter within half a period
  EXPECT_EQ(check("0.00\n0.01\n10.01\n"),
            (dir_ / "t.txt").string() +
                ":3: time step 10 s from the previous sample, not the vehicle file's "
                "sample_period_s 0.01 s (within half of it): the estimators step by that period");
  EXPECT_NE(check("0.00\n0.02\n0.04\n").find("t.txt:2: time step 0.02 s"), std::string::npos);
}

TEST(VehicleFile, FolderIsNamed) {
  const fs::path dir = fs::temp_directory_path() / "sideslip_vehicle_folder_test";
  fs::create_directories(dir);
  try {
    sideslip::host::load_vehicle_file(dir);
    ADD_FAILURE() << "a folder loaded as a vehicle file";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ":0: is a folder, not a vehicle file");
  }
  fs::remove_all(dir);
}

}  // namespace
