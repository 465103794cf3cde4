// The firmware's generated car layout (sideslip/car/car_layout.hpp, `sideslip dbc
// --emit-car-layout` at build time, cmake/CarLayout.cmake) against the host's run-time map
// (load_input_map) of the same DBC and map: equal field for field, and the ECU application behind
// firmware::CarBusEcu on the generated layout transmits the same frames, bit for bit, as `sideslip
// estimate --log
// --inputs` (transcode_to_bus_layout + run_ecu_offline) over the Stanford lap in that layout,
// clean and with E2E faults injected. Built once per layout (SIDESLIP_TEST_CAR_DBC / _MAP).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/input_map.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/car/car_layout.hpp"
#include "sideslip/firmware/car_bus.hpp"
#include "sideslip/firmware/ecu_app.hpp"

namespace sideslip::host {
namespace {

const std::string kSource = SIDESLIP_SOURCE_DIR;
const std::string kVehicle = kSource + "/vehicles/ferrari_250lm.toml";

bool same_descriptor(const hal::SignalDescriptor& a, const hal::SignalDescriptor& b) {
  // Every field but the name (the run-time map's descriptors are unnamed).
  return a.layout.start_bit == b.layout.start_bit && a.layout.length == b.layout.length &&
         a.layout.byte_order == b.layout.byte_order && a.layout.is_signed == b.layout.is_signed &&
         std::memcmp(&a.factor, &b.factor, sizeof a.factor) == 0 &&
         std::memcmp(&a.offset, &b.offset, sizeof a.offset) == 0 &&
         std::memcmp(&a.minimum, &b.minimum, sizeof a.minimum) == 0 &&
         std::memcmp(&a.maximum, &b.maximum, sizeof a.maximum) == 0 &&
         a.has_invalid == b.has_invalid && a.invalid_raw == b.invalid_raw &&
         a.key_min == b.key_min && a.key_max == b.key_max && a.invalid_bits == b.invalid_bits &&
         std::memcmp(&a.factor_f, &b.factor_f, sizeof a.factor_f) == 0 &&
         std::memcmp(&a.offset_f, &b.offset_f, sizeof a.offset_f) == 0;
}

TEST(CarLayout, GeneratedEqualsTheRunTimeMap) {
  const InputMap map = load_input_map(SIDESLIP_TEST_CAR_MAP, SIDESLIP_TEST_CAR_DBC);
  const firmware::CarLayout& g = car::kLayout;
  const firmware::CarLayout& r = map.layout;
  for (std::size_t i = 0; i < firmware::kCarInputCount; ++i) {
    SCOPED_TRACE("input " + std::to_string(i));
    const firmware::CarInputBinding& a = g.inputs[i];
    const firmware::CarInputBinding& b = r.inputs[i];
    EXPECT_EQ(a.message_id, b.message_id);
    EXPECT_EQ(a.extended, b.extended);
    EXPECT_EQ(a.dlc, b.dlc);
    ASSERT_EQ(a.value_count, b.value_count);
    for (std::size_t k = 0; k < a.value_count; ++k) {
      EXPECT_TRUE(same_descriptor(a.values[k], b.values[k]));
    }
    EXPECT_EQ(std::memcmp(&a.si_per_unit, &b.si_per_unit, sizeof a.si_per_unit), 0);
    EXPECT_EQ(a.invert, b.invert);
    EXPECT_EQ(a.has_sign, b.has_sign);
    if (a.has_sign) {
      EXPECT_TRUE(same_descriptor(a.sign, b.sign));
    }
    EXPECT_EQ(a.sign_negative, b.sign_negative);
    EXPECT_EQ(a.has_valid, b.has_valid);
    if (a.has_valid) {
      EXPECT_TRUE(same_descriptor(a.valid, b.valid));
    }
    EXPECT_EQ(a.valid_value, b.valid_value);
    EXPECT_EQ(a.hand_wheel, b.hand_wheel);
  }
  ASSERT_EQ(g.e2e_count, r.e2e_count);
  ASSERT_GT(g.e2e_count, 0U);
  for (std::size_t i = 0; i < g.e2e_count; ++i) {
    SCOPED_TRACE("e2e " + std::to_string(i));
    const firmware::CarE2eBinding& a = g.e2e[i];
    const firmware::CarE2eBinding& b = r.e2e[i];
    EXPECT_EQ(a.message_id, b.message_id);
    EXPECT_EQ(a.extended, b.extended);
    EXPECT_EQ(a.dlc, b.dlc);
    EXPECT_EQ(a.profile, b.profile);
    EXPECT_TRUE(same_descriptor(a.counter, b.counter));
    if (a.profile != firmware::CarE2eProfile::kCounter) {
      EXPECT_TRUE(same_descriptor(a.crc, b.crc));
    }
    EXPECT_EQ(a.data_id_list, b.data_id_list);
    EXPECT_EQ(a.data_id, b.data_id);
    EXPECT_EQ(a.crc_offset, b.crc_offset);
    EXPECT_EQ(a.p1_mode, b.p1_mode);
    if (a.p1_mode == hal::E2eP01DataIdMode::kNibble) {
      EXPECT_TRUE(same_descriptor(a.p1_nibble, b.p1_nibble));
    }
  }
  EXPECT_EQ(g.output_id, r.output_id);
  EXPECT_EQ(g.output_extended, r.output_extended);
}

struct Transmitted {
  std::vector<hal::CanFrame> frames;
  firmware::EcuCounters counters{};
};

// What `sideslip estimate --log --inputs` transmits (cmd_estimate: run_ecu_on_car_bus).
Transmitted host_run(const InputMap& map, const VehicleFile& v,
                     const std::vector<canlog::LogFrame>& car) {
  const EcuRunResult r = run_ecu_on_car_bus(map, car, v, {}, 0);
  Transmitted t;
  for (const canlog::LogFrame& f : r.output_frames) t.frames.push_back(f.timed.frame);
  t.counters = r.counters;
  return t;
}

// The firmware: EcuApplication behind CarBusEcu on the generated layout, configured as
// run_ecu_offline configures it.
Transmitted firmware_run(const VehicleFile& v, const std::vector<canlog::LogFrame>& car) {
  using App = firmware::EcuApplication<double, kEcuWindow>;
  firmware::EcuConfig<double> cfg;
  cfg.estimator = v.estimator;
  cfg.estimator.prior_mode = EcuRunOptions{}.prior_mode;
  cfg.cycle_us = static_cast<std::int64_t>(std::llround(v.estimator.sample_period_s * 1e6));
  auto app = std::make_unique<App>();
  EXPECT_EQ(app->configure(cfg), core::kStatusOk);
  firmware::CarBusEcu<App> front(&car::kLayout, v.estimator.vehicle.steering_ratio,
                                 v.estimator.sample_period_s);
  Transmitted t;
  for (const canlog::LogFrame& f : car) {
    front.on_frame(app.get(), f.timed.frame, f.timed.timestamp_us,
                   [&](const hal::CanFrame& o) { t.frames.push_back(o); });
  }
  t.counters = app->counters();
  return t;
}

void expect_same(const Transmitted& a, const Transmitted& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    const hal::CanFrame& x = a.frames[i];
    const hal::CanFrame& y = b.frames[i];
    const bool same = x.id == y.id && x.extended == y.extended && x.len == y.len &&
                      std::memcmp(x.data, y.data, x.len) == 0;
    if (!same && differing++ < 5) ADD_FAILURE() << "output frame " << i << " differs";
  }
  EXPECT_EQ(differing, 0U);
  EXPECT_EQ(a.counters.accepted, b.counters.accepted);
  EXPECT_EQ(a.counters.rejected_crc, b.counters.rejected_crc);
  EXPECT_EQ(a.counters.rejected_counter_repeated, b.counters.rejected_counter_repeated);
  EXPECT_EQ(a.counters.rejected_counter_jump, b.counters.rejected_counter_jump);
  EXPECT_EQ(a.counters.rejected_signal, b.counters.rejected_signal);
  EXPECT_EQ(a.counters.transmitted, b.counters.transmitted);
}

class CarLayoutLap : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path dir = SIDESLIP_STANFORD_DIR;
    ASSERT_TRUE(std::filesystem::exists(dir / "t.txt")) << "Stanford data missing at " << dir;
    v_ = load_vehicle_file(kVehicle);
    map_ = std::make_unique<InputMap>(load_input_map(SIDESLIP_TEST_CAR_MAP, SIDESLIP_TEST_CAR_DBC));
    car_ = convert_to_mapped_frames(load_dataset(dir), v_, *map_).frames;
  }
  VehicleFile v_;
  std::unique_ptr<InputMap> map_;
  std::vector<canlog::LogFrame> car_;
};

TEST_F(CarLayoutLap, FirmwareOnTheGeneratedLayoutTransmitsWhatTheHostRunTimePathDoes) {
  const Transmitted host = host_run(*map_, v_, car_);
  const Transmitted fw = firmware_run(v_, car_);
  ASSERT_GT(host.frames.size(), 50000U);  // one per 10 ms step of the 550-s lap
  EXPECT_EQ(host.frames.front().id, car::kLayout.output_id);
  expect_same(host, fw);
}

TEST_F(CarLayoutLap, WithE2eFaultsBothRejectAndCountTheSame) {
  std::size_t flipped = 0;
  std::size_t repeated = 0;
  std::map<std::uint32_t, hal::CanFrame> last;  // the previous frame of each ID, as sent
  for (std::size_t i = 0; i < car_.size(); ++i) {
    hal::CanFrame& f = car_[i].timed.frame;
    if (map_->protection(f.id, f.extended) == nullptr) continue;
    const auto prev = last.find(f.id);
    const hal::CanFrame sent = f;
    if (i % 211 == 0) {
      f.data[f.len - 1U] = static_cast<std::uint8_t>(f.data[f.len - 1U] ^ 0x20U);
      ++flipped;
    } else if (i % 307 == 0 && prev != last.end()) {
      f = prev->second;  // the sender repeated its last frame (same counter, valid CRC)
      ++repeated;
    }
    last[sent.id] = sent;
  }
  ASSERT_GT(flipped, 100U);
  ASSERT_GT(repeated, 100U);
  const Transmitted host = host_run(*map_, v_, car_);
  const Transmitted fw = firmware_run(v_, car_);
  EXPECT_GT(host.counters.rejected_crc, 0U);
  EXPECT_GT(host.counters.rejected_counter_repeated, 0U);
  expect_same(host, fw);
}

}  // namespace
}  // namespace sideslip::host
