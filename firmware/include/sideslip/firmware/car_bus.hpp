// A car's own bus layout in front of the ECU application (docs/input-map.md).
//
// A CarLayout names, for each estimator input, the car DBC's message and signals that carry it,
// and the end-to-end protection of those messages. It is built at run time on the host from an
// input map (tools/host/input_map.cpp) and generated at build time for the firmware from the same
// map (`sideslip dbc --emit-car-layout`, CMake cache variables SIDESLIP_CAR_DBC and
// SIDESLIP_CAR_INPUT_MAP). Both run the code below, so the firmware on a car's bus computes the
// same bits as `sideslip estimate --log --inputs`.
//
// CarBusTranscoder turns each car frame that carries mapped inputs into the dbc/sideslip.dbc
// frames of the same inputs (E2E-protected, yaw rate last), which EcuApplication then handles
// unchanged: sample assembly, staleness, triggering and the E2E receivers stay one code path.
//  - A value the layout marks unusable (qualifier, range, layout) goes out as the signal's
//    invalid value: the ECU rejects and counts it (rejected_signal).
//  - A protected car message carries its own counter into the frames it becomes (profile 1's
//    0..14 counter is unwrapped onto the 4-bit sequence), and a frame whose CRC or length fails
//    its profile goes out with a failing CRC: the ECU's receivers then reject and count repeated
//    counters, jumps and bad CRCs as on dbc/sideslip.dbc.
// Arithmetic is in double on every target (this is a gateway step per frame, not the estimator's
// hot path): the host run-time path is the reference, and float here would change bits.
// Portable: no heap, no exceptions, no OS calls.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/e2e.hpp"
#include "sideslip/hal/e2e_autosar.hpp"
#include "sideslip/hal/signal_codec.hpp"

namespace sideslip::firmware {

// Estimator inputs, in the order of bus::EstimatorInput / InputSignal.
enum class CarInput : std::uint8_t { kYawRate = 0, kLateralAccel, kSteeringAngle, kSpeed };
inline constexpr std::size_t kCarInputCount = 4;
inline constexpr std::size_t kCarMaxValueSignals = 4;  // e.g. four wheel speeds averaged
inline constexpr std::size_t kCarMaxE2eMessages = kCarInputCount;

// Where one estimator input lives on the car's bus.
struct CarInputBinding {
  std::uint32_t message_id{0};
  bool extended{false};
  std::uint8_t dlc{0};
  std::array<hal::SignalDescriptor, kCarMaxValueSignals> values{};  // averaged when several
  std::uint8_t value_count{0};
  double si_per_unit{1.0};  // the map's (or DBC's) unit -> SI
  bool invert{false};       // the car's sign is opposite to ISO 8855
  bool has_sign{false};     // magnitude + separate sign signal
  hal::SignalDescriptor sign{};
  std::int64_t sign_negative{1};  // sign raw value meaning negative
  bool has_valid{false};          // a qualifier signal
  hal::SignalDescriptor valid{};
  std::int64_t valid_value{0};  // the qualifier's valid raw value; any other: not usable
  bool hand_wheel{true};        // steering: hand-wheel angle (divided by the steering ratio)
};

enum class CarE2eProfile : std::uint8_t { kNone = 0, kCounter, kAutosarP1, kAutosarP2, kAutosarP5 };

// End-to-end protection of one car message.
struct CarE2eBinding {
  std::uint32_t message_id{0};
  bool extended{false};
  std::uint8_t dlc{0};
  CarE2eProfile profile{CarE2eProfile::kNone};
  hal::SignalDescriptor counter{};              // every profile but none
  hal::SignalDescriptor crc{};                  // autosar-p1/p2 (8 bits), autosar-p5 (16 bits)
  std::array<std::uint8_t, 16> data_id_list{};  // autosar-p2: DataIDList[counter]
  std::uint16_t data_id{0};                     // autosar-p1, autosar-p5
  std::uint8_t crc_offset{0};                   // autosar-p1/p5: byte of the CRC (low byte)
  hal::E2eP01DataIdMode p1_mode{hal::E2eP01DataIdMode::kBoth};
  hal::SignalDescriptor p1_nibble{};  // autosar-p1 nibble mode: the data ID's high-byte nibble
};

struct CarLayout {
  std::array<CarInputBinding, kCarInputCount> inputs{};
  std::array<CarE2eBinding, kCarMaxE2eMessages> e2e{};
  std::uint8_t e2e_count{0};
  // The estimate frame (dbc/sideslip.dbc's SSE_SideslipEstimate layout) goes out with this ID.
  std::uint32_t output_id{bus::SseSideslipEstimate::kId};
  bool output_extended{false};

  constexpr const CarInputBinding& binding(CarInput i) const {
    return inputs[static_cast<std::size_t>(i)];
  }
  constexpr const CarE2eBinding* protection(std::uint32_t id, bool ext) const {
    for (std::size_t i = 0; i < e2e_count; ++i) {
      if (e2e[i].message_id == id && e2e[i].extended == ext) return &e2e[i];
    }
    return nullptr;
  }
};

// The outcome of a car frame's own protection (checked before its inputs are used).
enum class CarE2eCheck : std::uint8_t { kOk, kBadCrc, kBadLength };

SIDESLIP_CODEC_INLINE constexpr bool is_car_message(const CarInputBinding& b,
                                                    const hal::CanFrame& f) {
  return f.id == b.message_id && f.extended == b.extended && !f.remote && !f.error;
}

// Inlined like the codec (SIDESLIP_CODEC_INLINE): out of line, the calls cost as much as the
// decoding on the host's run-time path (decode/input_map_runtime in tests/bench). The layout is
// read through each descriptor's FrameWindow (make_signal derives it), not recomputed per frame.
// The raw integer of a qualifier, sign or counter signal; false when it does not fit the frame.
SIDESLIP_CODEC_INLINE constexpr bool car_raw_integer(const hal::SignalDescriptor& s,
                                                     const hal::CanFrame& f, std::int64_t* value) {
  return hal::decode_frame_integer(s, f, value) != hal::SignalStatus::kLayoutError;
}

// The physical value of one signal (the DBC's scaling); false when the field does not fit the
// frame, or the raw value is the invalid one or outside the DBC range.
SIDESLIP_CODEC_INLINE constexpr bool car_physical(const hal::SignalDescriptor& s,
                                                  const hal::CanFrame& f, double* v) {
  return hal::decode_frame_signal(s, f, v) == hal::SignalStatus::kOk;
}

// The binding's estimator input in SI (road-wheel angle for steering). False when the frame is
// not the binding's message or its value must not be used (qualifier, range, layout).
SIDESLIP_CODEC_INLINE constexpr bool car_decode_input(const CarInputBinding& b, CarInput input,
                                                      const hal::CanFrame& f, double steering_ratio,
                                                      double* si) {
  if (!is_car_message(b, f) || static_cast<std::size_t>(f.len) < b.dlc) return false;
  std::int64_t raw = 0;
  if (b.has_valid && (!car_raw_integer(b.valid, f, &raw) || raw != b.valid_value)) return false;
  double sum = 0.0;
  for (std::size_t i = 0; i < b.value_count; ++i) {
    double v = 0.0;
    if (!car_physical(b.values[i], f, &v)) return false;
    sum += v;
  }
  double value = b.value_count == 1U ? sum : sum / static_cast<double>(b.value_count);
  if (b.has_sign) {
    if (!car_raw_integer(b.sign, f, &raw)) return false;
    if (raw == b.sign_negative) value = -value;
  }
  if (b.invert) value = -value;
  value *= b.si_per_unit;
  if (input == CarInput::kSteeringAngle && b.hand_wheel) value /= steering_ratio;
  *si = value;
  return true;
}

// The frame's CRC against its profile (kOk for none/counter), and its counter (0 without one).
constexpr CarE2eCheck car_check_e2e(const CarE2eBinding& e, const hal::CanFrame& f,
                                    std::uint32_t* counter) {
  *counter = 0;
  if (e.profile == CarE2eProfile::kNone) return CarE2eCheck::kOk;
  std::int64_t c = 0;
  if (f.len != e.dlc || !car_raw_integer(e.counter, f, &c)) return CarE2eCheck::kBadLength;
  *counter = static_cast<std::uint32_t>(c);
  const std::size_t len = f.len;
  switch (e.profile) {
    case CarE2eProfile::kNone:
    case CarE2eProfile::kCounter:
      return CarE2eCheck::kOk;
    case CarE2eProfile::kAutosarP1: {
      if (c > 14) return CarE2eCheck::kBadCrc;  // 15 is not a profile-1 counter value
      if (e.p1_mode == hal::E2eP01DataIdMode::kNibble) {
        std::int64_t nibble = 0;
        if (!car_raw_integer(e.p1_nibble, f, &nibble)) return CarE2eCheck::kBadLength;
        if (nibble != ((e.data_id >> 8U) & 0x0FU)) return CarE2eCheck::kBadCrc;
      }
      return f.data[e.crc_offset] == hal::e2e_p01_crc(f.data, len, e.crc_offset, e.data_id,
                                                      e.p1_mode, static_cast<std::uint8_t>(c))
                 ? CarE2eCheck::kOk
                 : CarE2eCheck::kBadCrc;
    }
    case CarE2eProfile::kAutosarP2:
      return f.data[0] == hal::e2e_p02_crc(f.data, len, e.data_id_list) ? CarE2eCheck::kOk
                                                                        : CarE2eCheck::kBadCrc;
    case CarE2eProfile::kAutosarP5: {
      const auto crc =
          static_cast<std::uint16_t>(f.data[e.crc_offset] | (f.data[e.crc_offset + 1U] << 8U));
      return crc == hal::e2e_p05_crc(f.data, len, e.crc_offset, e.data_id) ? CarE2eCheck::kOk
                                                                           : CarE2eCheck::kBadCrc;
    }
  }
  return CarE2eCheck::kOk;
}

// Writes counter and CRC into a frame whose signals are already encoded (the sender side, used by
// `sideslip convert` and the tests). Profile 1 takes the counter mod 15.
constexpr void car_protect_e2e(const CarE2eBinding& e, std::uint32_t counter, hal::CanFrame* f) {
  // Only a frame of the message's length: the CRC offsets below are inside it (load_input_map
  // and the generated layout check the layout against the DLC).
  if (e.profile == CarE2eProfile::kNone || f->len != e.dlc) return;
  const std::size_t len = f->len;
  const std::uint8_t bits = e.counter.layout.length;
  const std::uint64_t mask = bits >= 32U ? 0xFFFFFFFFU : (std::uint64_t{1} << bits) - 1U;
  const std::uint32_t value = e.profile == CarE2eProfile::kAutosarP1
                                  ? counter % 15U
                                  : static_cast<std::uint32_t>(counter & mask);
  hal::encode_integer(e.counter, static_cast<std::int64_t>(value), hal::SignalStatus::kOk, f->data,
                      len);
  if (e.profile == CarE2eProfile::kAutosarP1) {
    if (e.p1_mode == hal::E2eP01DataIdMode::kNibble) {
      hal::encode_integer(e.p1_nibble, static_cast<std::int64_t>((e.data_id >> 8U) & 0x0FU),
                          hal::SignalStatus::kOk, f->data, len);
    }
    f->data[e.crc_offset] = hal::e2e_p01_crc(f->data, len, e.crc_offset, e.data_id, e.p1_mode,
                                             static_cast<std::uint8_t>(value));
  } else if (e.profile == CarE2eProfile::kAutosarP2) {
    f->data[0] = hal::e2e_p02_crc(f->data, len, e.data_id_list);
  } else if (e.profile == CarE2eProfile::kAutosarP5) {
    const std::uint16_t crc = hal::e2e_p05_crc(f->data, len, e.crc_offset, e.data_id);
    f->data[e.crc_offset] = static_cast<std::uint8_t>(crc & 0xFFU);
    f->data[e.crc_offset + 1U] = static_cast<std::uint8_t>(crc >> 8U);
  }
}

// Order of the inputs inside one car frame: the yaw rate last (it triggers the ECU's step).
inline constexpr CarInput kCarFrameOrder[kCarInputCount] = {
    CarInput::kSpeed, CarInput::kSteeringAngle, CarInput::kLateralAccel, CarInput::kYawRate};

// Car frames -> dbc/sideslip.dbc frames (see the top of this file). One per bus; stateful (our own
// counters for unprotected car messages, the previous hand-wheel angle for its rate signal).
class CarBusTranscoder {
 public:
  // steering_ratio: road-wheel -> hand-wheel; cycle_s: the sample period (hand-wheel rate).
  constexpr CarBusTranscoder(const CarLayout* layout, double steering_ratio, double cycle_s)
      : layout_(layout), ratio_(steering_ratio), dt_(cycle_s) {}

  // Writes the frames car frame f becomes into out[0..n) and returns n (0: not a mapped message).
  std::size_t transcode(const hal::CanFrame& f, hal::CanFrame (&out)[kCarInputCount]) {
    const CarE2eBinding* e2e = layout_->protection(f.id, f.extended);
    bool have_counter = false;
    std::uint8_t counter = 0;
    bool corrupt = false;
    if (e2e != nullptr && !f.remote && !f.error) {
      std::uint32_t c = 0;
      corrupt = car_check_e2e(*e2e, f, &c) != CarE2eCheck::kOk;
      counter = sequence(*e2e, c, corrupt);
      have_counter = true;
    }
    std::size_t n = 0;
    for (CarInput input : kCarFrameOrder) {
      const CarInputBinding& b = layout_->binding(input);
      if (!is_car_message(b, f)) continue;
      double si = 0.0;
      const bool usable = car_decode_input(b, input, f, ratio_, &si);
      out[n++] = write(input, usable ? si : 0.0, usable, have_counter, counter, corrupt);
    }
    return n;
  }

 private:
  // The 4-bit counter the frames of a protected car message carry: its own counter mod 16, or
  // for profile 1 (0..14) the running sequence advanced by the counter's step mod 15.
  std::uint8_t sequence(const CarE2eBinding& e, std::uint32_t c, bool corrupt) {
    if (e.profile != CarE2eProfile::kAutosarP1) {
      return static_cast<std::uint8_t>(c & hal::kE2eCounterMask);
    }
    const std::size_t k = static_cast<std::size_t>(&e - layout_->e2e.data());
    P1Sequence& s = p1_[k];
    if (corrupt || c > 14U) return s.out;  // fails its CRC anyway; the sequence does not move
    if (!s.started) {
      s.started = true;
      s.out = static_cast<std::uint8_t>(c & hal::kE2eCounterMask);
    } else {
      const std::uint32_t step = (c + 15U - s.last) % 15U;
      s.out = static_cast<std::uint8_t>((s.out + step) & hal::kE2eCounterMask);
    }
    s.last = c;
    return s.out;
  }

  // True when `value` (bus units) fits the dbc/sideslip.dbc signal d without clamping: a car
  // layout may span more (VW's hand-wheel angle to 800 deg, wheel speeds to 655 km/h) and a
  // clamped value must not reach the ECU as a good one.
  static bool fits(const hal::SignalDescriptor& d, double value) {
    std::uint8_t scratch[hal::kCanFdMaxPayload] = {};
    return hal::encode_signal(d, value, hal::SignalStatus::kOk, scratch, sizeof scratch) ==
           hal::SignalStatus::kOk;
  }

  // usable false: the value goes out as the signal's invalid value (the ECU rejects it), also
  // when dbc/sideslip.dbc's signal cannot carry it.
  hal::CanFrame write(CarInput input, double si, bool usable, bool have_counter,
                      std::uint8_t car_counter, bool corrupt) {
    hal::CanFrame f;
    std::uint8_t& next = next_counter_[static_cast<std::size_t>(input)];
    const std::uint8_t counter = have_counter ? car_counter : next;
    next = static_cast<std::uint8_t>((counter + 1U) & hal::kE2eCounterMask);
    std::uint16_t data_id = 0;
    switch (input) {
      case CarInput::kYawRate: {
        bus::EscYawRate::Values<double> v;
        v.yaw_rate_degps = hal::radps_to_degps(si);
        usable = usable && fits(bus::EscYawRate::kYawRate, v.yaw_rate_degps);
        v.yaw_rate_status = usable ? hal::SignalStatus::kOk : hal::SignalStatus::kInvalid;
        bus::EscYawRate::encode(v, &f);
        data_id = static_cast<std::uint16_t>(bus::EscYawRate::kE2eDataId);
        break;
      }
      case CarInput::kLateralAccel: {
        bus::EscLateralAccel::Values<double> v;
        v.lateral_accel_mps2 = si;
        usable = usable && fits(bus::EscLateralAccel::kLateralAccel, si);
        v.lateral_accel_status = usable ? hal::SignalStatus::kOk : hal::SignalStatus::kInvalid;
        v.longitudinal_accel_status = hal::SignalStatus::kInvalid;  // not an estimator input
        bus::EscLateralAccel::encode(v, &f);
        data_id = static_cast<std::uint16_t>(bus::EscLateralAccel::kE2eDataId);
        break;
      }
      case CarInput::kSteeringAngle: {
        bus::SasSteeringAngle::Values<double> v;
        // The bus carries the hand-wheel angle; the ECU divides by the steering ratio again.
        const double swa_deg = hal::rad_to_deg(si * ratio_);
        const double change = swa_deg - prev_swa_deg_;
        usable = usable && fits(bus::SasSteeringAngle::kSteeringAngle, swa_deg);
        v.steering_angle_deg = swa_deg;
        v.steering_angle_status = usable ? hal::SignalStatus::kOk : hal::SignalStatus::kInvalid;
        v.steering_angle_calibrated = true;
        v.steering_angle_speed_degps = usable ? (change < 0.0 ? -change : change) / dt_ : 0.0;
        if (usable) prev_swa_deg_ = swa_deg;
        bus::SasSteeringAngle::encode(v, &f);
        data_id = static_cast<std::uint16_t>(bus::SasSteeringAngle::kE2eDataId);
        break;
      }
      case CarInput::kSpeed: {
        bus::EscVehicleSpeed::Values<double> v;
        v.vehicle_speed_kph = hal::mps_to_kph(si);
        v.vehicle_direction = si > 0.0 ? 1U : 0U;  // a negative speed does not fit: unusable
        usable = usable && fits(bus::EscVehicleSpeed::kVehicleSpeed, v.vehicle_speed_kph);
        v.vehicle_speed_status = usable ? hal::SignalStatus::kOk : hal::SignalStatus::kInvalid;
        bus::EscVehicleSpeed::encode(v, &f);
        data_id = static_cast<std::uint16_t>(bus::EscVehicleSpeed::kE2eDataId);
        break;
      }
    }
    hal::e2e_protect(&f, data_id, counter);
    // A single flipped bit in the CRC-covered payload: CRC-8 detects every one.
    if (corrupt) f.data[f.len - 1U] = static_cast<std::uint8_t>(f.data[f.len - 1U] ^ 0x01U);
    return f;
  }

  struct P1Sequence {
    bool started{false};
    std::uint32_t last{0};
    std::uint8_t out{0};
  };

  const CarLayout* layout_;
  double ratio_;
  double dt_;
  std::array<std::uint8_t, kCarInputCount> next_counter_{};  // of unprotected car messages
  std::array<P1Sequence, kCarMaxE2eMessages> p1_{};
  double prev_swa_deg_{0.0};
};

// The ECU application on a car's bus: each car frame is transcoded and handed to the application
// as run_ecu_offline() hands a log (on_timer() then on_frame() per frame, in order); output frames
// get the layout's output ID. `emit` is called with each output frame. A frame that carries no
// mapped input (another ID, or a remote / error frame) does not reach the application, exactly as
// the host drops it; the platform filters the bus to the mapped IDs and drives on_timer() by its
// clock when they fall silent.
template <typename App>
class CarBusEcu {
 public:
  constexpr CarBusEcu(const CarLayout* layout, double steering_ratio, double cycle_s)
      : layout_(layout), transcoder_(layout, steering_ratio, cycle_s) {}

  // With `step`, each emit() sees the step that produced its frame in *step.
  template <typename Emit>
  void on_frame(App* app, const hal::CanFrame& f, std::int64_t t_us, Emit&& emit,
                typename App::Step* step = nullptr) {
    hal::CanFrame frames[kCarInputCount];
    const std::size_t n = transcoder_.transcode(f, frames);
    hal::CanFrame out;
    for (std::size_t i = 0; i < n; ++i) {
      while (app->on_timer(t_us, &out, step)) emit(relabel(&out));
      if (app->on_frame(frames[i], t_us, &out, step)) emit(relabel(&out));
    }
  }

  template <typename Emit>
  void on_timer(App* app, std::int64_t now_us, Emit&& emit, typename App::Step* step = nullptr) {
    hal::CanFrame out;
    while (app->on_timer(now_us, &out, step)) emit(relabel(&out));
  }

 private:
  const hal::CanFrame& relabel(hal::CanFrame* out) const {
    out->id = layout_->output_id;
    out->extended = layout_->output_extended;
    return *out;
  }

  const CarLayout* layout_;
  CarBusTranscoder transcoder_;
};

}  // namespace sideslip::firmware
