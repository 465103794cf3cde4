// The input map and its run-time codec (tools/host/input_map.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "canlog/vector_log.hpp"
#include "host/can_drive.hpp"
#include "host/csv_output.hpp"
#include "host/errors.hpp"
#include "host/input_map.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/e2e_autosar.hpp"

namespace sideslip::host {
namespace {

const std::string kSource = SIDESLIP_SOURCE_DIR;
const std::string kSideslipDbc = kSource + "/dbc/sideslip.dbc";
const std::string kSelfMap = kSource + "/tests/tools/input_map/sideslip_self.toml";
const std::string kCarDbc = kSource + "/tests/tools/input_map/car_b.dbc";
const std::string kCarMap = kSource + "/tests/tools/input_map/car_b.toml";
const std::string kVehicle = kSource + "/vehicles/demo_sedan.toml";

bool same_bits(double a, double b) {
  std::uint64_t x = 0;
  std::uint64_t y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

// A drive sweeping every input over most of its range, with values off the DBC grids.
Dataset sweep_drive(std::size_t n) {
  Dataset d;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * 0.01;
    const double s = std::sin(0.7 * t) + 0.3 * std::sin(5.3 * t);
    d.t_s.push_back(t);
    d.speed_mps.push_back(0.5 + 40.0 * (0.5 + 0.5 * std::sin(0.11 * t + 0.4)));
    d.yaw_rate_radps.push_back(0.6 * s);
    d.lateral_accel_mps2.push_back(14.0 * std::cos(0.9 * t) * s);
    d.steering_angle_rad.push_back(0.3 * std::sin(1.3 * t + 0.2));
  }
  return d;
}

// Every frame of a converted (generated-codec) log, read back from the file, decodes through the
// run-time path with the self map to the same physical values and estimator inputs, bit for bit.
TEST(InputMap, SelfMapDecodesBitExactLikeTheGeneratedCodec) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kSelfMap, kSideslipDbc);
  const Dataset d = sweep_drive(6000);
  const auto path = std::filesystem::temp_directory_path() / "sideslip_self_map.log";
  canlog::write_candump_file(path.string(), convert_to_frames(d, v));
  const canlog::ReadResult log = canlog::read_log(path.string());
  std::filesystem::remove(path);
  const double ratio = v.estimator.vehicle.steering_ratio;
  std::size_t compared[kMappedInputCount] = {};
  for (const canlog::LogFrame& lf : log.frames) {
    const hal::CanFrame& f = lf.timed.frame;
    bus::for_each_input_message([&](auto message) {
      using M = decltype(message);
      if (f.id != M::kId) return;
      typename M::template Values<double> gv;
      // kSignalNotOk: another signal of the frame is invalid (ESC_LateralAccel's longitudinal
      // acceleration), which the ECU accepts as well.
      const hal::DecodeStatus ds = M::decode(f, &gv);
      ASSERT_TRUE(ds == hal::DecodeStatus::kOk || ds == hal::DecodeStatus::kSignalNotOk);
      const auto i = static_cast<MappedInput>(static_cast<int>(M::kInput));
      const InputBinding& b = map.binding(i);
      double generated = 0.0;
      if constexpr (M::kInput == bus::EstimatorInput::kYawRate) generated = gv.yaw_rate_degps;
      if constexpr (M::kInput == bus::EstimatorInput::kLateralAccel) {
        generated = gv.lateral_accel_mps2;
      }
      if constexpr (M::kInput == bus::EstimatorInput::kSteeringAngle) {
        generated = gv.steering_angle_deg;
      }
      if constexpr (M::kInput == bus::EstimatorInput::kSpeed) generated = gv.vehicle_speed_kph;
      double runtime = 0.0;
      ASSERT_TRUE(decode_physical(b.values.front(), f, &runtime));
      EXPECT_TRUE(same_bits(runtime, generated))
          << M::kName << ": " << runtime << " vs " << generated;
      double si_generated = 0.0;
      double si_runtime = 0.0;
      ASSERT_TRUE(M::to_input(gv, ratio, &si_generated));
      ASSERT_TRUE(decode_input(b, f, ratio, &si_runtime));
      EXPECT_TRUE(same_bits(si_runtime, si_generated))
          << M::kName << ": " << si_runtime << " vs " << si_generated;
      ++compared[static_cast<std::size_t>(i)];
    });
  }
  EXPECT_EQ(compared[0], d.size());
  EXPECT_EQ(compared[1], d.size());
  EXPECT_EQ(compared[2], d.size());
  EXPECT_EQ(compared[3], d.size() / 2);  // speed every 20 ms
}

// Hand-built ESP12 / SAS11 / WHL_SPD11 payloads of car_b.dbc, values worked out by hand.
TEST(InputMap, SecondLayoutDecodesHandBuiltFrames) {
  const InputMap map = load_input_map(kCarMap, kCarDbc);
  hal::CanFrame esp;
  esp.id = 0x220;
  esp.len = 8;
  // YAW_RATE: Intel, bits 40..52, raw 4095 + 1000 = 5095 -> 10.00 deg/s.
  esp.data[5] = 0xE7;  // 5095 = 0x13E7
  esp.data[6] = 0x13;
  // LAT_ACCEL: Motorola MSB at bit 23, 12 bits signed: raw -500 = 0xE0C -> byte 2 = 0xE0, byte 3
  // high nibble 0xC. -0.5 g right-positive = +0.5 g left = 4.903325 m/s^2 after invert.
  esp.data[2] = 0xE0;
  esp.data[3] = 0xC0;
  double si = 0.0;
  ASSERT_TRUE(decode_input(map.binding(MappedInput::kYawRate), esp, 16.0, &si));
  EXPECT_NEAR(si, 10.0 * 3.14159265358979323846 / 180.0, 1e-12);
  ASSERT_TRUE(decode_input(map.binding(MappedInput::kLateralAccel), esp, 16.0, &si));
  EXPECT_NEAR(si, 0.5 * 9.80665, 1e-12);
  esp.data[0] = 1;  // YAW_RATE_STAT not 0: the yaw rate is unusable
  EXPECT_FALSE(decode_input(map.binding(MappedInput::kYawRate), esp, 16.0, &si));

  hal::CanFrame sas;
  sas.id = 0x2B0;
  sas.len = 5;
  sas.data[0] = 0xE8;  // SAS_Angle raw 1000 = 100.0 deg, SAS_Sign (bit 15) = 1: negative
  sas.data[1] = 0x83;
  ASSERT_TRUE(decode_input(map.binding(MappedInput::kSteeringAngle), sas, 16.0, &si));
  EXPECT_NEAR(si, -100.0 * 3.14159265358979323846 / 180.0 / 16.0, 1e-12);

  hal::CanFrame whl;
  whl.id = 0x386;
  whl.len = 8;
  whl.data[4] = 0x80;  // RL raw 3200 = 0xC80 = 100 km/h
  whl.data[5] = 0x0C;
  whl.data[6] = 0x80;  // RR raw 3456 = 0xD80 = 108 km/h
  whl.data[7] = 0x0D;
  ASSERT_TRUE(decode_input(map.binding(MappedInput::kSpeed), whl, 16.0, &si));
  EXPECT_NEAR(si, 104.0 / 3.6, 1e-12);
  whl.id = 0x387;  // another message: not this input
  EXPECT_FALSE(decode_input(map.binding(MappedInput::kSpeed), whl, 16.0, &si));
}

// Encoding into car_b's layout and decoding back returns each input within half its LSB.
// A value the layout cannot carry goes out flagged, as the ESC would send it: the qualifier set
// to its invalid value (self map: YawRateQualifier, GenSigInvalidValue 3), or without a
// qualifier the value signal's GenSigInvalidValue (LateralAccel -32768); decode_input refuses
// exactly those frames.
TEST(InputMap, ClampedValuesGoOutFlaggedAndAreRefused) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kSelfMap, kSideslipDbc);
  Dataset d = sweep_drive(200);
  for (double& a : d.lateral_accel_mps2) a = std::clamp(a, -40.0, 40.0);  // inside +-50 m/s^2
  d.lateral_accel_mps2[10] = 80.0;                                        // outside
  d.yaw_rate_radps[20] = 7.0;  // 401 deg/s, outside +-327.67
  const MappedConvertResult c = convert_to_mapped_frames(d, v, map);
  const auto ay = static_cast<std::size_t>(MappedInput::kLateralAccel);
  const auto yr = static_cast<std::size_t>(MappedInput::kYawRate);
  EXPECT_EQ(c.flagged_samples[ay], 1U);
  EXPECT_EQ(c.flagged_samples[yr], 1U);
  EXPECT_EQ(c.flagged_samples[static_cast<std::size_t>(MappedInput::kSpeed)], 0U);
  for (std::size_t n : c.clamped_unflagged_samples) EXPECT_EQ(n, 0U);
  const double ratio = v.estimator.vehicle.steering_ratio;
  std::size_t refused[kMappedInputCount] = {};
  for (const canlog::LogFrame& lf : c.frames) {
    const std::size_t row = static_cast<std::size_t>(lf.timed.timestamp_us / 10000);
    for (std::size_t i : {ay, yr}) {
      const InputBinding& b = map.bindings[i];
      if (lf.timed.frame.id != b.message_id) continue;
      double si = 0.0;
      const bool ok = decode_input(b, lf.timed.frame, ratio, &si);
      const std::size_t bad_row = i == ay ? 10U : 20U;
      EXPECT_EQ(ok, row != bad_row) << "input " << i << " row " << row;
      if (ok) continue;
      ++refused[i];
      std::int64_t raw = 0;
      if (i == yr) {
        ASSERT_EQ(hal::decode_integer(b.valid->descriptor, lf.timed.frame.data, 8U, &raw),
                  hal::SignalStatus::kInvalid);
        EXPECT_EQ(raw, 3);
      } else {
        ASSERT_EQ(hal::decode_integer(b.values[0].descriptor, lf.timed.frame.data, 8U, &raw),
                  hal::SignalStatus::kInvalid);
        EXPECT_EQ(raw, -32768);
      }
    }
  }
  EXPECT_EQ(refused[ay], 1U);
  EXPECT_EQ(refused[yr], 1U);
}

TEST(InputMap, SecondLayoutRoundTripsWithinHalfAnLsb) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kCarMap, kCarDbc);
  Dataset d = sweep_drive(3000);
  for (double& a : d.lateral_accel_mps2) a *= 0.9;  // inside +-2.047 g
  for (double& r : d.yaw_rate_radps) r *= 0.8;      // inside +-40.95 deg/s
  const MappedConvertResult c = convert_to_mapped_frames(d, v, map);
  EXPECT_EQ(c.saturated_values, 0U);
  ASSERT_EQ(c.frames.size(), 3 * d.size());  // ESP12, SAS11, WHL_SPD11 per sample
  const double ratio = v.estimator.vehicle.steering_ratio;
  const double deg = 3.14159265358979323846 / 180.0;
  const double half_lsb[kMappedInputCount] = {0.005 * deg, 0.0005 * 9.80665, 0.05 * deg / ratio,
                                              0.015625 / 3.6};
  const double* truth[kMappedInputCount] = {d.yaw_rate_radps.data(), d.lateral_accel_mps2.data(),
                                            d.steering_angle_rad.data(), d.speed_mps.data()};
  std::size_t decoded = 0;
  for (std::size_t n = 0; n < c.frames.size(); ++n) {
    const std::size_t k = n / 3;
    for (std::size_t i = 0; i < kMappedInputCount; ++i) {
      double si = 0.0;
      if (!decode_input(map.bindings[i], c.frames[n].timed.frame, ratio, &si)) continue;
      EXPECT_LE(std::fabs(si - truth[i][k]), half_lsb[i] * (1 + 1e-9)) << "input " << i;
      ++decoded;
    }
  }
  EXPECT_EQ(decoded, 4 * d.size());
}

// Transcoding: a usable car_b value becomes the dbc/sideslip.dbc frame the ECU decodes to the same
// input (within sideslip.dbc's half LSB); a value its validity signal marks unusable goes out as
// the invalid value, which the generated to_input() refuses.
TEST(InputMap, TranscodingKeepsValuesAndMarksUnusableOnesInvalid) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kCarMap, kCarDbc);
  canlog::LogFrame lf;
  lf.timed.timestamp_us = 7000;
  hal::CanFrame& esp = lf.timed.frame;
  esp.id = 0x220;
  esp.len = 8;
  esp.data[5] = 0xE7;  // YAW_RATE 10.00 deg/s
  esp.data[6] = 0x13;
  esp.data[2] = 0xE0;  // LAT_ACCEL -0.5 g, inverted: +4.903325 m/s^2
  esp.data[3] = 0xC0;
  std::vector<canlog::LogFrame> out = transcode_to_bus_layout(map, {lf}, v);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].timed.frame.id, bus::EscLateralAccel::kId);  // the trigger (yaw rate) last
  EXPECT_EQ(out[1].timed.frame.id, bus::EscYawRate::kId);
  EXPECT_EQ(out[1].timed.timestamp_us, 7000);
  bus::EscLateralAccel::Values<double> ay;
  bus::EscLateralAccel::decode(out[0].timed.frame, &ay);
  double si = 0.0;
  ASSERT_TRUE(bus::EscLateralAccel::to_input(ay, 16.0, &si));
  EXPECT_NEAR(si, 4.903325, 0.005);
  bus::EscYawRate::Values<double> yaw;
  ASSERT_EQ(bus::EscYawRate::decode(out[1].timed.frame, &yaw), hal::DecodeStatus::kOk);
  ASSERT_TRUE(bus::EscYawRate::to_input(yaw, 16.0, &si));
  EXPECT_NEAR(si, 10.0 * 3.14159265358979323846 / 180.0, 1e-9);
  esp.data[0] = 2;  // YAW_RATE_STAT not 0
  out = transcode_to_bus_layout(map, {lf}, v);
  ASSERT_EQ(out.size(), 2U);
  bus::EscYawRate::decode(out[1].timed.frame, &yaw);
  EXPECT_EQ(yaw.yaw_rate_status, hal::SignalStatus::kInvalid);
  EXPECT_FALSE(bus::EscYawRate::to_input(yaw, 16.0, &si));
  lf.timed.frame.id = 0x221;  // not a mapped message: nothing goes to the ECU
  EXPECT_TRUE(transcode_to_bus_layout(map, {lf}, v).empty());
}

// A value the car's layout carries but dbc/sideslip.dbc's signal cannot (a 790 deg hand-wheel
// angle: SteeringAngle spans +-780 deg) goes to the ECU as unusable, not clamped into a good one.
TEST(InputMap, TranscodingMarksValuesBeyondTheEcuLayoutUnusable) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kCarMap, kCarDbc);
  const InputBinding& b = map.binding(MappedInput::kSteeringAngle);
  auto frame_with = [&](double hand_wheel_deg) {
    canlog::LogFrame lf;
    lf.timed.timestamp_us = 3000;
    hal::CanFrame& f = lf.timed.frame;
    f.id = b.message_id;
    f.len = static_cast<std::uint8_t>(b.dlc);
    EXPECT_EQ(hal::encode_signal(b.values.front().descriptor, hand_wheel_deg,
                                 hal::SignalStatus::kOk, f.data, f.len),
              hal::SignalStatus::kOk);
    return lf;
  };
  for (const double deg : {779.0, 790.0}) {
    const std::vector<canlog::LogFrame> out = transcode_to_bus_layout(map, {frame_with(deg)}, v);
    ASSERT_EQ(out.size(), 1U);
    bus::SasSteeringAngle::Values<double> sas;
    bus::SasSteeringAngle::decode(out[0].timed.frame, &sas);
    double si = 0.0;
    EXPECT_EQ(bus::SasSteeringAngle::to_input(sas, v.estimator.vehicle.steering_ratio, &si),
              deg < 780.0)
        << deg << " deg";
    if (deg < 780.0) {
      EXPECT_NEAR(sas.steering_angle_deg, deg, 0.051);
    } else {
      EXPECT_EQ(sas.steering_angle_status, hal::SignalStatus::kInvalid);
    }
  }
}

// Signals that share bits (in the DBC, or one signal named twice) and a value signal with factor
// 0 are refused, naming the map's table line and the DBC: they decoded without a word.
TEST(InputMap, OverlappingSignalsAndAZeroFactorAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "sideslip_map_overlap";
  std::filesystem::create_directories(dir);
  const std::string dbc = (dir / "car.dbc").string();
  const std::string path = (dir / "m.toml").string();
  write_text_file(dbc,
                  "VERSION \"\"\nBO_ 544 ESP12: 8 ESC\n"
                  " SG_ YAW_RATE : 0|16@1- (0.01,0) [-327|327] \"deg/s\" X\n"
                  " SG_ LAT_ACCEL : 8|16@1- (0.01,0) [-327|327] \"m/s^2\" X\n"
                  " SG_ LAT_ZERO : 32|16@1- (0,0) [-327|327] \"m/s^2\" X\n"
                  " SG_ LAT_OK : 32|16@1- (0.01,0) [-327|327] \"m/s^2\" X\n"
                  " SG_ STAT : 48|2@1+ (1,0) [0|3] \"\" X\n"
                  " SG_ MOTO : 55|4@0+ (1,0) [0|15] \"\" X\n"
                  "BO_ 688 SAS11: 8 SAS\n SG_ ANGLE : 0|16@1- (0.001,0) [-32|32] \"rad\" X\n"
                  " SG_ SPEED : 16|16@1+ (0.01,0) [0|655] \"m/s\" X\n"
                  " SG_ SPEED2 : 32|16@1+ (0.01,0) [0|655] \"m/s\" X\n");
  const auto write = [&](const std::string& lateral, const std::string& speed) {
    write_text_file(path,
                    "[yaw_rate]\nmessage = \"ESP12\"\nsignal = \"YAW_RATE\"\n"
                    "[lateral_accel]\nmessage = \"ESP12\"\n" +
                        lateral +
                        "\n[steering_angle]\nmessage = \"SAS11\"\nsignal = \"ANGLE\"\n"
                        "position = \"road_wheel\"\n[speed]\nmessage = \"SAS11\"\n" +
                        speed + "\n");
  };
  const auto error_of = [&]() -> std::string {
    try {
      (void)load_input_map(path, dbc);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string ok_speed = "signals = [\"SPEED\", \"SPEED2\"]";
  // a_y overlapping the yaw rate's bits 0..15 (bits 8..23): refused across the two tables.
  write("signal = \"LAT_ACCEL\"", ok_speed);
  EXPECT_NE(error_of().find("m.toml:4: [lateral_accel]: signals 'LAT_ACCEL' and 'YAW_RATE' share "
                            "bits of message 'ESP12' with [yaw_rate]"),
            std::string::npos)
      << error_of();
  write("signal = \"LAT_OK\"\nvalid_signal = \"STAT\"", ok_speed);
  EXPECT_EQ(error_of(), "accepted");
  // Motorola: start bit 55 (the MSB) and 4 bits down are bits 55..52, clear of STAT's 48..49.
  write("signal = \"LAT_OK\"\nvalid_signal = \"MOTO\"", ok_speed);
  EXPECT_EQ(error_of(), "accepted");
  // Within one table: the value and its qualifier.
  write("signal = \"LAT_OK\"\nvalid_signal = \"LAT_ZERO\"", ok_speed);
  EXPECT_NE(error_of().find("m.toml:4: [lateral_accel]: signals 'LAT_OK' and 'LAT_ZERO' share "
                            "bits of message 'ESP12' (DBC "),
            std::string::npos)
      << error_of();
  write("signal = \"LAT_OK\"", "signals = [\"SPEED\", \"SPEED\"]");
  EXPECT_NE(error_of().find("m.toml:11: [speed]: signals 'SPEED' and 'SPEED' share bits"),
            std::string::npos)
      << error_of();
  write("signal = \"LAT_ZERO\"", ok_speed);
  EXPECT_NE(
      error_of().find("m.toml:4: [lateral_accel]: signal 'ESP12.LAT_ZERO' has factor 0 in the "
                      "DBC: it carries no value"),
      std::string::npos)
      << error_of();
  std::filesystem::remove_all(dir);
}

TEST(InputMap, UnitsAreCaseInsensitiveAndMustFitTheQuantity) {
  const auto dir = std::filesystem::temp_directory_path() / "sideslip_map_units";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.toml").string();
  auto write = [&](const std::string& yaw_unit) {
    write_text_file(path, "[yaw_rate]\nmessage = \"ESP12\"\nsignal = \"YAW_RATE\"\nunit = \"" +
                              yaw_unit +
                              "\"\n[lateral_accel]\nmessage = \"ESP12\"\nsignal = \"LAT_ACCEL\"\n"
                              "[steering_angle]\nmessage = \"SAS11\"\nsignal = \"SAS_Angle\"\n"
                              "position = \"road_wheel\"\n[speed]\nmessage = \"WHL_SPD11\"\n"
                              "signal = \"WHL_SPD_FL\"\n");
  };
  write("RAD/S");
  EXPECT_DOUBLE_EQ(load_input_map(path, kCarDbc).binding(MappedInput::kYawRate).si_per_unit, 1.0);
  write("Deg/S");
  EXPECT_DOUBLE_EQ(load_input_map(path, kCarDbc).binding(MappedInput::kYawRate).si_per_unit,
                   3.14159265358979323846 / 180.0);
  write("rad");  // an angle is not an angular rate
  EXPECT_THROW(load_input_map(path, kCarDbc), InputError);
  write("km/h");
  try {
    load_input_map(path, kCarDbc);
    ADD_FAILURE() << "km/h accepted for a yaw rate";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.toml:4: [yaw_rate]: unit 'km/h' does not fit"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("car_b.dbc"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sideslip::host

namespace sideslip::host {
namespace {

const std::string kVwDbc = kSource + "/vehicles/can/vw_mqb.dbc";
const std::string kVwMap = kSource + "/vehicles/can/vw_mqb.toml";

// CRC-8H2F bit by bit (poly 0x2F, init 0xFF, xor-out 0xFF), as AUTOSAR's CRC library specifies
// it: independent of the table in hal/e2e_autosar.hpp.
std::uint8_t crc8h2f_bitwise(const std::vector<std::uint8_t>& bytes) {
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc = static_cast<std::uint8_t>(crc ^ b);
    for (int i = 0; i < 8; ++i) {
      const unsigned wide = crc;
      crc = (wide & 0x80U) != 0U ? static_cast<std::uint8_t>((wide << 1U) ^ 0x2FU)
                                 : static_cast<std::uint8_t>(wide << 1U);
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

// E2E profile 2 as E2E_P02 defines it: bytes 1..7, then DataIDList[counter].
std::uint8_t p02_expected(const hal::CanFrame& f, std::uint8_t data_id) {
  std::vector<std::uint8_t> bytes(f.data + 1, f.data + f.len);
  bytes.push_back(data_id);
  return crc8h2f_bitwise(bytes);
}

std::uint8_t vw_data_id(std::uint32_t id, unsigned counter) {
  static constexpr std::uint8_t kEsp21[16] = {0xB4, 0xEF, 0xF8, 0x49, 0x1E, 0xE5, 0xC2, 0xC0,
                                              0x97, 0x19, 0x3C, 0xC9, 0xF1, 0x98, 0xD6, 0x61};
  return id == 0x101 ? 0xAA : id == 0x86 ? 0x86 : kEsp21[counter];
}

TEST(InputMapE2e, VwMqbConvertWritesProfile2CountersAndCrcs) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kVwMap, kVwDbc);
  ASSERT_EQ(map.e2e.size(), 3U);
  const MappedConvertResult r = convert_to_mapped_frames(sweep_drive(200), v, map);
  ASSERT_EQ(r.frames.size(), 600U);  // ESP_21, LWI_01, ESP_02 per sample
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    const hal::CanFrame& f = r.frames[i].timed.frame;
    const unsigned counter = f.data[1] & 0x0FU;
    EXPECT_EQ(counter, (i / 3) % 16) << "frame " << i;
    EXPECT_EQ(f.data[0], p02_expected(f, vw_data_id(f.id, counter))) << "frame " << i;
    std::uint32_t c = 0;
    EXPECT_EQ(check_e2e(*map.protection(f.id, false), f, &c), E2eFrameCheck::kOk);
  }
}

// CRC faults and repeated counters in the car's profile-2 frames reach the ECU's E2E receivers as
// the same faults, so they are rejected and counted as on dbc/sideslip.dbc.
TEST(InputMapE2e, VwMqbFaultsAreRejectedAndCountedByTheEcu) {
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(kVwMap, kVwDbc);
  std::vector<canlog::LogFrame> frames = convert_to_mapped_frames(sweep_drive(3000), v, map).frames;
  const EcuRunResult clean = run_ecu_offline(v, transcode_to_bus_layout(map, frames, v), {});
  std::size_t crc_faults = 0;
  std::size_t repeats = 0;
  std::size_t esp02_seen = 0;
  const hal::CanFrame* previous_esp02 = nullptr;
  bool previous_corrupt = false;
  for (canlog::LogFrame& lf : frames) {
    hal::CanFrame& f = lf.timed.frame;
    if (f.id != 0x101) continue;
    ++esp02_seen;
    const bool corrupt = esp02_seen % 97 == 0;
    if (corrupt) {
      f.data[5] = static_cast<std::uint8_t>(f.data[5] ^ 0x10U);  // a bit flipped on the bus
      ++crc_faults;
    } else if (esp02_seen % 89 == 0 && previous_esp02 != nullptr && !previous_corrupt) {
      const std::int64_t t = lf.timed.timestamp_us;
      f = *previous_esp02;  // the sender repeated its last frame (same counter, valid CRC)
      lf.timed.timestamp_us = t;
      ++repeats;
    }
    previous_esp02 = &f;
    previous_corrupt = corrupt;
  }
  ASSERT_GT(crc_faults, 20U);
  ASSERT_GT(repeats, 20U);
  std::uint32_t c = 0;
  std::size_t bad_seen = 0;
  for (const canlog::LogFrame& lf : frames) {
    const E2eBinding* e = map.protection(lf.timed.frame.id, false);
    bad_seen += check_e2e(*e, lf.timed.frame, &c) == E2eFrameCheck::kBadCrc ? 1U : 0U;
  }
  EXPECT_EQ(bad_seen, crc_faults);
  const EcuRunResult faulty = run_ecu_offline(v, transcode_to_bus_layout(map, frames, v), {});
  // ESP_02 carries two inputs: each fault reaches two of the ECU's receivers.
  EXPECT_EQ(faulty.counters.rejected_crc - clean.counters.rejected_crc, 2 * crc_faults);
  EXPECT_EQ(faulty.counters.rejected_counter_repeated - clean.counters.rejected_counter_repeated,
            2 * repeats);
  EXPECT_EQ(clean.counters.rejected_crc, 0U);
  EXPECT_EQ(clean.counters.rejected_counter_repeated, 0U);
}

// The VW map with ESP_02 under AUTOSAR profile 1 instead (data ID 0x1234, both bytes): the
// counter runs 0..14, convert writes the CRC the library call chain gives, and the ECU sees
// neither a jump at the wrap nor a fault on a clean drive; CRC faults are rejected and counted.
TEST(InputMapE2e, Profile1CountersWrapAtFourteenAndFaultsAreCounted) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sideslip_e2e_p1";
  std::filesystem::create_directories(dir);
  std::ifstream in(kVwMap);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from =
      "[e2e.ESP_02]\nprofile = \"autosar-p2\"\ncounter_signal = \"COUNTER\"\n"
      "crc_signal = \"CHECKSUM\"\ndata_ids = [0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA,\n"
      "            0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA]";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(),
               "[e2e.ESP_02]\nprofile = \"autosar-p1\"\ndata_id_mode = \"both\"\n"
               "counter_signal = \"COUNTER\"\ncrc_signal = \"CHECKSUM\"\ndata_ids = [0x1234]");
  const std::string path = (dir / "vw_p1.toml").string();
  std::ofstream(path) << text;
  const VehicleFile v = load_vehicle_file(kVehicle);
  const InputMap map = load_input_map(path, kVwDbc);
  std::vector<canlog::LogFrame> frames = convert_to_mapped_frames(sweep_drive(3000), v, map).frames;
  std::size_t esp02 = 0;
  for (const canlog::LogFrame& lf : frames) {
    const hal::CanFrame& f = lf.timed.frame;
    if (f.id != 0x101) continue;
    const unsigned counter = f.data[1] & 0x0FU;
    ASSERT_EQ(counter, esp02 % 15) << "ESP_02 frame " << esp02;
    ASSERT_EQ(f.data[0], hal::e2e_p01_crc(f.data, f.len, 0, 0x1234, hal::E2eP01DataIdMode::kBoth,
                                          static_cast<std::uint8_t>(counter)));
    ++esp02;
  }
  ASSERT_GT(esp02, 200U);  // many wraps of the 0..14 counter
  const EcuRunResult clean = run_ecu_offline(v, transcode_to_bus_layout(map, frames, v), {});
  EXPECT_EQ(clean.counters.rejected_crc, 0U);
  EXPECT_EQ(clean.counters.rejected_counter_jump, 0U);
  EXPECT_EQ(clean.counters.rejected_counter_repeated, 0U);
  std::size_t faults = 0;
  std::size_t seen = 0;
  for (canlog::LogFrame& lf : frames) {
    hal::CanFrame& f = lf.timed.frame;
    if (f.id != 0x101 || ++seen % 101 != 0) continue;
    f.data[4] = static_cast<std::uint8_t>(f.data[4] ^ 0x04U);
    ++faults;
  }
  ASSERT_GT(faults, 20U);
  const EcuRunResult faulty = run_ecu_offline(v, transcode_to_bus_layout(map, frames, v), {});
  // ESP_02 carries two inputs: each fault reaches two of the ECU's receivers.
  EXPECT_EQ(faulty.counters.rejected_crc, 2 * faults);
  // The unwrapped counter still shows repeats and lost frames across the 14 -> 0 wrap: ESP_02's
  // frames with counter 13 and 14 of one round dropped (a jump of 3 to the next 0), and later one
  // frame sent twice.
  std::vector<canlog::LogFrame> lossy;
  std::size_t round_seen = 0;
  bool dropped = false;
  bool repeated = false;
  for (const canlog::LogFrame& lf : convert_to_mapped_frames(sweep_drive(3000), v, map).frames) {
    const hal::CanFrame& f = lf.timed.frame;
    if (f.id == 0x101) {
      const unsigned c = f.data[1] & 0x0FU;
      if (c == 0) ++round_seen;
      if (round_seen == 20 && (c == 13 || c == 14)) {
        dropped = true;
        continue;
      }
      if (round_seen == 40 && c == 5 && !repeated) {
        lossy.push_back(lf);
        repeated = true;
      }
    }
    lossy.push_back(lf);
  }
  ASSERT_TRUE(dropped && repeated);
  const EcuRunResult lost = run_ecu_offline(v, transcode_to_bus_layout(map, lossy, v), {});
  EXPECT_EQ(lost.counters.rejected_counter_jump, 2U);
  EXPECT_EQ(lost.counters.rejected_counter_repeated, 2U);
  EXPECT_EQ(lost.counters.rejected_crc, 0U);
}

TEST(InputMapE2e, BadProfilesNameTheMapLineAndTheDbc) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sideslip_e2e_maps";
  std::filesystem::create_directories(dir);
  std::ifstream in(kVwMap);
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  struct Case {
    std::string from, to, expect;
  };
  const Case cases[] = {
      {"profile = \"autosar-p2\"\ncounter_signal = \"COUNTER\"\ncrc_signal = \"CHECKSUM\"\n"
       "data_ids = [0xAA",
       "profile = \"autosar-p1\"\ncounter_signal = \"COUNTER\"\ncrc_signal = \"CHECKSUM\"\n"
       "data_ids = [0xAA",
       "autosar-p1 needs data_ids = [one integer 0..65535]"},
      {"profile = \"autosar-p2\"\ncounter_signal = \"COUNTER\"\ncrc_signal = \"CHECKSUM\"\n"
       "data_ids = [0xAA",
       "profile = \"autosar-p1\"\ndata_id_mode = \"odd\"\ncounter_signal = \"COUNTER\"\n"
       "crc_signal = \"CHECKSUM\"\ndata_ids = [0xAA",
       "data_id_mode 'odd' must be both, alt, low or nibble"},
      {"profile = \"autosar-p2\"", "profile = \"autosar-p2\"\ndata_id_mode = \"both\"",
       "data_id_mode and data_id_nibble_signal belong to autosar-p1"},
      {"profile = \"autosar-p2\"", "profile = \"autosar-p9\"", "unknown profile 'autosar-p9'"},
      {"crc_signal = \"CHECKSUM\"", "crc_signal = \"CHECKSUMX\"", "has no signal 'CHECKSUMX'"},
      {"crc_signal = \"CHECKSUM\"", "crc_signal = \"ESP_Gierrate\"", "needs the CRC in bits 0..7"},
      {"data_ids = [0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA,\n",
       "data_ids = [0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA,\n", "16 integers 0..255"},
      {"[e2e.ESP_21]", "[e2e.ESP_05]", "carries no mapped input"},
      {"[e2e.ESP_21]", "[e2e.NO_SUCH]", "message 'NO_SUCH' is not in the DBC"},
      {"counter_signal = \"COUNTER\"", "counter_signal = \"ESP_QBit_Gierrate\"",
       "fewer than 4 bits"},
      {"counter_signal = \"COUNTER\"", "counter_signal = \"COUNTER\"\nfoo = 1",
       "unknown key 'foo'"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::size_t at = good.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    std::string text = good;
    text.replace(at, c.from.size(), c.to);
    const std::string path = (dir / ("bad" + std::to_string(i++) + ".toml")).string();
    std::ofstream(path) << text;
    try {
      (void)load_input_map(path, kVwDbc);
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path + ":"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
      EXPECT_NE(what.find("vw_mqb.dbc"), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace sideslip::host
