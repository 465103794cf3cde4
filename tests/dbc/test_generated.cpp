// The code generated from dbc/sideslip.dbc: descriptors equal what the parser reads, the issue's
// bus requirements hold, hand-computed frames decode/encode, every message round trips, and
// nothing allocates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "dbc/dbc_parser.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"

namespace bus = sideslip::bus;
namespace dbc = sideslip::dbc;
namespace hal = sideslip::hal;

// Heap allocations of this test program so far (alloc_counter.cpp replaces operator new).
long allocation_count();

namespace {

const dbc::Database& project_dbc() {
  static const dbc::Database db = [] {
    dbc::ParseResult r =
        dbc::parse_dbc_file(std::string(SIDESLIP_SOURCE_DIR) + "/dbc/sideslip.dbc");
    if (r.error) {
      ADD_FAILURE() << r.error->message;
      return dbc::Database{};
    }
    return *r.database;
  }();
  return db;
}

TEST(GeneratedDbc, DescriptorsEqualTheParsedDbc) {
  const dbc::Database& db = project_dbc();
  ASSERT_EQ(bus::kMessageCount, db.messages.size());
  std::size_t index = 0;
  bus::for_each_message([&](auto message) {
    using M = decltype(message);
    const dbc::Message& m = db.messages[index++];
    SCOPED_TRACE(m.name);
    EXPECT_EQ(std::string(M::kName), m.name);
    EXPECT_EQ(M::kId, m.id);
    EXPECT_EQ(M::kExtended, m.extended);
    EXPECT_EQ(M::kDlc, m.dlc);
    EXPECT_EQ(static_cast<double>(M::kCycleTimeMs), db.message_number(m, "GenMsgCycleTime", -1));
    EXPECT_EQ(static_cast<double>(M::kE2eDataId), db.message_number(m, "E2EDataId", -1));
    ASSERT_EQ(M::kSignalCount, m.signals.size());
    for (std::size_t i = 0; i < M::kSignalCount; ++i) {
      const hal::SignalDescriptor& g = M::kSignals[i];
      const dbc::Signal& s = m.signals[i];
      EXPECT_EQ(std::string(g.name), s.name);
      EXPECT_EQ(g.layout.start_bit, s.start_bit);
      EXPECT_EQ(g.layout.length, s.length);
      EXPECT_EQ(g.layout.byte_order == hal::ByteOrder::kLittleEndian,
                s.byte_order == dbc::ByteOrder::kLittleEndian);
      EXPECT_EQ(g.layout.is_signed, s.is_signed);
      EXPECT_EQ(g.factor, s.factor);
      EXPECT_EQ(g.offset, s.offset);
      EXPECT_EQ(g.minimum, s.minimum);
      EXPECT_EQ(g.maximum, s.maximum);
      const auto inv = s.attributes.find("GenSigInvalidValue");
      EXPECT_EQ(g.has_invalid, inv != s.attributes.end());
      if (inv != s.attributes.end()) {
        EXPECT_EQ(static_cast<double>(g.invalid_raw), inv->second.number);
        // The VAL_ table names the same raw value "Invalid".
        bool named = false;
        for (const dbc::ValueDescription& v : s.value_descriptions) {
          named = named || (v.value == g.invalid_raw && v.description == "Invalid");
        }
        EXPECT_TRUE(named) << s.name;
      }
    }
  });
}

// Bits covered by a descriptor, as a payload mask.
template <std::size_t N>
void field_mask(const hal::SignalDescriptor& d, std::uint8_t (&mask)[N]) {
  std::memset(mask, 0, N);
  ASSERT_TRUE(hal::insert_raw(mask, N, d.layout, ~std::uint64_t{0}));
}

TEST(GeneratedDbc, BusRequirementsOfTheIssue) {
  EXPECT_EQ(bus::EscYawRate::kCycleTimeMs, 10U);
  EXPECT_EQ(bus::EscLateralAccel::kCycleTimeMs, 10U);
  EXPECT_EQ(bus::SasSteeringAngle::kCycleTimeMs, 10U);
  EXPECT_EQ(bus::EscVehicleSpeed::kCycleTimeMs, 20U);
  EXPECT_EQ(bus::EscYawRate::kYawRate.factor, 0.01);
  EXPECT_EQ(bus::EscLateralAccel::kLateralAccel.factor, 0.01);
  EXPECT_EQ(bus::SasSteeringAngle::kSteeringAngle.factor, 0.1);
  EXPECT_EQ(bus::EscVehicleSpeed::kVehicleSpeed.factor, 0.01);
  bool intel = false;
  bool motorola = false;
  bool is_signed = false;
  bus::for_each_message([&](auto message) {
    using M = decltype(message);
    SCOPED_TRACE(M::kName);
    EXPECT_NE(M::kE2eDataId, 0U);
    std::uint8_t mask[M::kDlc];
    field_mask(M::kCrc, mask);  // CRC = byte 0
    EXPECT_EQ(mask[0], 0xFF);
    for (std::size_t i = 1; i < M::kDlc; ++i) EXPECT_EQ(mask[i], 0);
    field_mask(M::kAliveCounter, mask);  // counter = low nibble of byte 1
    EXPECT_EQ(mask[0], 0);
    EXPECT_EQ(mask[1], 0x0F);
    for (std::size_t i = 0; i < M::kSignalCount; ++i) {
      const hal::SignalDescriptor& d = M::kSignals[i];
      intel = intel || d.layout.byte_order == hal::ByteOrder::kLittleEndian;
      motorola = motorola || d.layout.byte_order == hal::ByteOrder::kBigEndian;
      is_signed = is_signed || d.layout.is_signed;
      if (i >= 2) {  // data signals (after CRC and counter); 1-bit flags need no invalid value
        EXPECT_TRUE(d.has_invalid || d.layout.length == 1) << d.name;
      }
    }
  });
  EXPECT_TRUE(intel && motorola && is_signed);
}

TEST(GeneratedDbc, HandComputedFrames) {
  hal::CanFrame f{};
  f.id = 0x130;
  f.len = 8;
  const std::uint8_t yaw[8] = {0x00, 0x15, 0xD2, 0x04, 0, 0, 0, 0};
  std::memcpy(f.data, yaw, 8);
  bus::EscYawRate::Values<double> y{};
  ASSERT_EQ(bus::EscYawRate::decode(f, &y), hal::DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(y.yaw_rate_degps, 12.34);
  EXPECT_EQ(y.alive_counter, 5);
  EXPECT_EQ(y.yaw_rate_qualifier, 1);

  f.id = 0x131;
  const std::uint8_t lat[8] = {0x00, 0x07, 0xFB, 0x2E, 0x01, 0xF4, 0, 0};
  std::memcpy(f.data, lat, 8);
  bus::EscLateralAccel::Values<float> a{};
  ASSERT_EQ(bus::EscLateralAccel::decode(f, &a), hal::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(a.lateral_accel_mps2, -12.34F);
  EXPECT_FLOAT_EQ(a.longitudinal_accel_mps2, 5.0F);
  EXPECT_EQ(a.alive_counter, 7);

  f.id = 0x0C2;
  const std::uint8_t sas[8] = {0x00, 0x13, 0x2E, 0xFB, 0x19, 0, 0, 0};
  std::memcpy(f.data, sas, 8);
  bus::SasSteeringAngle::Values<double> s{};
  ASSERT_EQ(bus::SasSteeringAngle::decode(f, &s), hal::DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(s.steering_angle_deg, -123.4);
  EXPECT_DOUBLE_EQ(s.steering_angle_speed_degps, 100.0);
  EXPECT_TRUE(s.steering_angle_calibrated);
  EXPECT_EQ(s.alive_counter, 3);

  f.id = 0x1A0;
  f.len = 4;
  const std::uint8_t spd[4] = {0x00, 0x1A, 0x27, 0x10};
  std::memcpy(f.data, spd, 4);
  bus::EscVehicleSpeed::Values<double> v{};
  ASSERT_EQ(bus::EscVehicleSpeed::decode(f, &v), hal::DecodeStatus::kOk);
  EXPECT_DOUBLE_EQ(v.vehicle_speed_kph, 100.0);
  EXPECT_EQ(v.vehicle_direction, 1);  // Forward
  EXPECT_EQ(v.alive_counter, 10);
  f.data[2] = 0xFF;
  f.data[3] = 0xFF;
  EXPECT_EQ(bus::EscVehicleSpeed::decode(f, &v), hal::DecodeStatus::kSignalNotOk);
  EXPECT_EQ(v.vehicle_speed_status, hal::SignalStatus::kInvalid);
  f.data[2] = 0x75;
  f.data[3] = 0x31;  // 30001 = 300.01 km/h, above [0|300]
  EXPECT_EQ(bus::EscVehicleSpeed::decode(f, &v), hal::DecodeStatus::kSignalNotOk);
  EXPECT_EQ(v.vehicle_speed_status, hal::SignalStatus::kOutOfRange);
  f.len = 3;
  EXPECT_EQ(bus::EscVehicleSpeed::decode(f, &v), hal::DecodeStatus::kWrongLength);
  f.len = 4;
  f.id = 0x1A1;
  EXPECT_EQ(bus::EscVehicleSpeed::decode(f, &v), hal::DecodeStatus::kWrongId);
  EXPECT_EQ(bus::EscVehicleSpeed::decode<double>(f, nullptr), hal::DecodeStatus::kNullArgument);

  bus::SseSideslipEstimate::Values<float> out{};
  out.sideslip_angle_deg = 1.234F;
  out.estimated_yaw_rate_degps = 12.34F;
  out.sideslip_angle_sigma_deg = 0.5F;
  out.estimate_state = 1;  // degraded
  out.low_speed_mode = true;
  out.yaw_rate_stale = true;
  out.steering_angle_stale = true;
  out.alive_counter = 14;
  hal::CanFrame o{};
  ASSERT_EQ(bus::SseSideslipEstimate::encode(out, &o), hal::EncodeStatus::kOk);
  // byte 1: low speed (bit 14) | state 1 (bits 12-13) | counter 14; sigma 250 in 12 bits;
  // stale flags yaw rate (bit 60) and steering (bit 62) in the high nibble of byte 7.
  const std::uint8_t expect[8] = {0x00, 0x5E, 0xD2, 0x04, 0xD2, 0x04, 0xFA, 0x50};
  EXPECT_EQ(o.id, 0x3E0U);
  EXPECT_EQ(o.len, 8);
  EXPECT_FALSE(o.extended);
  EXPECT_FALSE(o.fd);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(o.data[i], expect[i]) << i;
  out.sideslip_angle_sigma_status = hal::SignalStatus::kInvalid;
  out.sideslip_angle_deg = 45.0F;  // beyond [-30|30]
  ASSERT_EQ(bus::SseSideslipEstimate::encode(out, &o), hal::EncodeStatus::kSaturated);
  EXPECT_EQ(o.data[2], 0x30);  // 30000 = 0x7530
  EXPECT_EQ(o.data[3], 0x75);
  EXPECT_EQ(o.data[6], 0xFF);  // invalid sigma: raw 4095 in 12 bits
  EXPECT_EQ(o.data[7], 0x5F);
  out.sideslip_angle_deg = std::nanf("");
  o.data[2] = 0xAA;
  EXPECT_EQ(bus::SseSideslipEstimate::encode(out, &o), hal::EncodeStatus::kRejected);
  EXPECT_EQ(o.data[2], 0xAA);  // untouched
}

struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
};

// Random in-range raw values (and sometimes the invalid one) -> frame -> decode -> encode must
// give the same bytes, in float and in double.
template <typename Scalar>
void round_trip_every_message() {
  Rng rng{7};
  bus::for_each_message([&](auto message) {
    using M = decltype(message);
    SCOPED_TRACE(M::kName);
    for (int trial = 0; trial < 2000; ++trial) {
      hal::CanFrame in{};
      in.id = M::kId;
      in.extended = M::kExtended;
      in.len = static_cast<std::uint8_t>(M::kDlc);
      for (std::size_t i = 0; i < M::kSignalCount; ++i) {
        const hal::SignalDescriptor& d = M::kSignals[i];
        std::uint64_t key = d.key_min + rng.next() % (d.key_max - d.key_min + 1U);
        std::uint64_t bits = hal::key_to_bits(key, d.layout);
        if (d.has_invalid && (bits == d.invalid_bits || rng.next() % 8U == 0U))
          bits = d.invalid_bits;
        ASSERT_TRUE(hal::insert_raw(in.data, M::kDlc, d.layout, bits));
      }
      typename M::template Values<Scalar> v{};
      const hal::DecodeStatus ds = M::decode(in, &v);
      ASSERT_TRUE(ds == hal::DecodeStatus::kOk || ds == hal::DecodeStatus::kSignalNotOk);
      hal::CanFrame out{};
      ASSERT_EQ(M::encode(v, &out), hal::EncodeStatus::kOk);
      ASSERT_EQ(out.id, in.id);
      ASSERT_EQ(out.len, in.len);
      ASSERT_EQ(std::memcmp(out.data, in.data, M::kDlc), 0) << "trial " << trial;
    }
  });
}

// E2E layout and the estimator-input map, as generated: the E2E descriptors are the messages'
// CRC / counter signals of the DBC, the roles follow the cycle times, and to_input applies the
// qualifiers and SI conversions that the ECU used to hand-code.
TEST(GeneratedDbc, E2eConstantsComeFromTheDbc) {
  const dbc::Database& db = project_dbc();
  std::size_t protected_messages = 0;
  bus::for_each_message([&](auto m) {
    using M = decltype(m);
    const dbc::Message* msg = db.find_message(M::kId, M::kExtended);
    ASSERT_NE(msg, nullptr) << M::kName;
    EXPECT_EQ(M::kE2eProtected, db.message_number(*msg, "E2EDataId", 0.0) != 0.0) << M::kName;
    if constexpr (M::kE2eProtected) {
      ++protected_messages;
      EXPECT_EQ(std::string(M::kE2eCrcSignal), std::string(M::kName) + "_CRC");
      EXPECT_EQ(std::string(M::kE2eCounterSignal), std::string(M::kName) + "_AliveCounter");
      const dbc::Signal* crc = msg->find_signal(M::kE2eCrcSignal);
      const dbc::Signal* ctr = msg->find_signal(M::kE2eCounterSignal);
      ASSERT_NE(crc, nullptr);
      ASSERT_NE(ctr, nullptr);
      EXPECT_EQ(M::kE2eCrc.layout.start_bit, crc->start_bit);
      EXPECT_EQ(M::kE2eCounter.layout.start_bit, ctr->start_bit);
      EXPECT_EQ(M::kE2eCounter.layout.length, 4U);
    }
  });
  EXPECT_EQ(protected_messages, 5U);
}

TEST(GeneratedDbc, InputMapRolesAndConversions) {
  static_assert(bus::EscYawRate::kInputRole == bus::InputRole::kTrigger);
  static_assert(bus::EscLateralAccel::kInputRole == bus::InputRole::kCycleWitness);
  static_assert(bus::SasSteeringAngle::kInputRole == bus::InputRole::kCycleWitness);
  static_assert(bus::EscVehicleSpeed::kInputRole == bus::InputRole::kPlain);  // 20 ms
  std::size_t inputs = 0;
  bus::for_each_input_message([&](auto m) {
    EXPECT_EQ(static_cast<std::size_t>(decltype(m)::kInput), inputs) << decltype(m)::kName;
    ++inputs;
  });
  EXPECT_EQ(inputs, bus::kEstimatorInputCount);

  double si = -1.0;
  bus::EscYawRate::Values<double> y;
  y.yaw_rate_degps = 180.0;
  ASSERT_TRUE(bus::EscYawRate::to_input(y, 1.0, &si));
  EXPECT_DOUBLE_EQ(si, 3.14159265358979323846);
  y.yaw_rate_qualifier = 1U;  // sensor not OK
  EXPECT_FALSE(bus::EscYawRate::to_input(y, 1.0, &si));
  y.yaw_rate_qualifier = 0U;
  y.yaw_rate_status = hal::SignalStatus::kInvalid;
  EXPECT_FALSE(bus::EscYawRate::to_input(y, 1.0, &si));

  bus::SasSteeringAngle::Values<double> st;
  st.steering_angle_deg = 90.0;
  st.steering_angle_calibrated = true;
  ASSERT_TRUE(bus::SasSteeringAngle::to_input(st, 15.0, &si));
  EXPECT_DOUBLE_EQ(si, 3.14159265358979323846 / 2.0 / 15.0);  // road-wheel angle
  st.steering_angle_calibrated = false;
  EXPECT_FALSE(bus::SasSteeringAngle::to_input(st, 15.0, &si));

  bus::EscVehicleSpeed::Values<double> sp;
  sp.vehicle_speed_kph = 36.0;
  sp.vehicle_direction = 1U;  // forward
  ASSERT_TRUE(bus::EscVehicleSpeed::to_input(sp, 1.0, &si));
  EXPECT_DOUBLE_EQ(si, 10.0);
  sp.vehicle_direction = 2U;  // reverse: outside the model, fused as standstill
  ASSERT_TRUE(bus::EscVehicleSpeed::to_input(sp, 1.0, &si));
  EXPECT_EQ(si, 0.0);
  sp.vehicle_direction = 3U;  // invalid
  EXPECT_FALSE(bus::EscVehicleSpeed::to_input(sp, 1.0, &si));

  bus::EscLateralAccel::Values<float> a;
  a.lateral_accel_mps2 = 4.5F;
  float sif = 0.0F;
  ASSERT_TRUE(bus::EscLateralAccel::to_input(a, 1.0F, &sif));
  EXPECT_EQ(sif, 4.5F);
}

TEST(GeneratedDbc, EveryMessageRoundTripsDouble) {
  round_trip_every_message<double>();
}
TEST(GeneratedDbc, EveryMessageRoundTripsFloat) {
  round_trip_every_message<float>();
}

TEST(GeneratedDbc, DecodeAndEncodeDoNotAllocate) {
  hal::CanFrame f{};
  f.len = 8;
  const long before = allocation_count();
  int decoded = 0;
  for (std::uint32_t id = 0; id < 0x800U; ++id) {
    f.id = id;
    bus::for_each_message([&](auto message) {
      using M = decltype(message);
      typename M::template Values<float> v{};
      if (M::decode(f, &v) != hal::DecodeStatus::kWrongId) {
        ++decoded;
        hal::CanFrame o{};
        (void)M::encode(v, &o);
      }
    });
  }
  EXPECT_EQ(decoded, 5);
  EXPECT_EQ(allocation_count(), before);
}

}  // namespace
