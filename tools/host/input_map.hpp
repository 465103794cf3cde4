// The input map: which message and signal of a car's own DBC carries each estimator input
// (docs/input-map.md), and the run-time codec that decodes / encodes those signals on the host.
//
// The codec builds hal::SignalDescriptor values from the parsed DBC at run time and calls the
// same hal::decode_signal / encode_signal the generated codec inlines, so a signal decodes to the
// same bits either way (tests/tools/test_input_map.cpp checks it against dbc/sideslip.dbc).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/firmware/car_bus.hpp"
#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/signal_codec.hpp"

namespace sideslip::host {

using MappedInput = firmware::CarInput;  // kYawRate, kLateralAccel, kSteeringAngle, kSpeed
constexpr std::size_t kMappedInputCount = firmware::kCarInputCount;

enum class SteeringPosition : std::uint8_t { kHandWheel, kRoadWheel };

// One DBC signal as the run-time codec uses it (the descriptor itself is unnamed: "").
struct MappedSignal {
  std::string name;
  hal::SignalDescriptor descriptor{};
};

// Where one estimator input lives on the car's bus.
struct InputBinding {
  MappedInput input{MappedInput::kYawRate};
  std::string message_name;
  std::uint32_t message_id{0};
  bool extended{false};
  std::size_t dlc{0};
  std::vector<MappedSignal> values;  // one signal, or several averaged ([speed] signals)
  double si_per_unit{1.0};           // the map's (or DBC's) unit -> SI
  bool invert{false};                // the car's sign is opposite to ISO 8855
  std::optional<MappedSignal> sign;  // magnitude + separate sign bit
  std::int64_t sign_negative{1};     // sign raw value meaning negative
  std::optional<MappedSignal> valid;
  std::int64_t valid_value{0};  // valid raw value; any other means the value is not usable
  SteeringPosition position{SteeringPosition::kHandWheel};  // [steering_angle] only
  firmware::CarInputBinding car{};  // the same, as the portable decoder takes it (car_bus.hpp)
};

// End-to-end protection of one of the car's messages ([e2e.MESSAGE] in the map).
enum class E2eProfile : std::uint8_t { kNone, kCounter, kAutosarP1, kAutosarP2, kAutosarP5 };

struct E2eBinding {
  std::string message_name;
  std::uint32_t message_id{0};
  bool extended{false};
  std::size_t dlc{0};
  E2eProfile profile{E2eProfile::kNone};
  MappedSignal counter;             // every profile but none
  std::optional<MappedSignal> crc;  // autosar-p1 (8 bits), autosar-p2 (byte 0), autosar-p5 (16)
  std::array<std::uint8_t, 16> data_id_list{};  // autosar-p2: DataIDList[counter]
  std::uint16_t data_id{0};                     // autosar-p1, autosar-p5
  std::size_t crc_offset{0};                    // autosar-p1/p5: byte of the CRC (low byte)
  hal::E2eP01DataIdMode p1_mode{hal::E2eP01DataIdMode::kBoth};  // autosar-p1
  std::optional<MappedSignal> p1_nibble;  // autosar-p1 nibble mode: the data ID nibble signal
  firmware::CarE2eBinding car{};          // the same, as the portable checker takes it
};

// The outcome of a car frame's own protection (checked before its inputs are used).
using E2eFrameCheck = firmware::CarE2eCheck;

struct InputMap {
  std::string map_path;
  std::string dbc_path;
  std::array<InputBinding, kMappedInputCount> bindings{};
  std::vector<E2eBinding> e2e;  // the protected messages among the mapped ones
  // [output]: the ID the estimate frame (dbc/sideslip.dbc's SSE_SideslipEstimate) goes out with.
  std::uint32_t output_id{bus::SseSideslipEstimate::kId};
  bool output_extended{false};
  // All of the above as the portable gateway takes it (firmware/car_bus.hpp): the host run-time
  // path and the generated firmware layout run the same code on it.
  firmware::CarLayout layout{};

  const E2eBinding* protection(std::uint32_t id, bool extended) const {
    for (const E2eBinding& e : e2e) {
      if (e.message_id == id && e.extended == extended) return &e;
    }
    return nullptr;
  }

  const InputBinding& binding(MappedInput i) const { return bindings[static_cast<std::size_t>(i)]; }
};

// Reads the map and resolves it against the DBC. Throws InputError naming the map's file:line and
// the DBC (unknown key or unit, a message or signal the DBC lacks, a unit that does not fit).
InputMap load_input_map(const std::string& map_path, const std::string& dbc_path);

// The physical value (the DBC's scaling, bus units, before unit, sign and invert) of one signal.
// False when the field does not fit the frame or the raw value is outside the DBC range.
bool decode_physical(const MappedSignal& s, const hal::CanFrame& frame, double* value);

// The binding's estimator input in SI (road-wheel angle for steering, divided by steering_ratio
// when the map gives a hand-wheel angle). False when the frame is not the binding's message or
// its value must not be used (validity signal, range, layout).
bool decode_input(const InputBinding& b, const hal::CanFrame& frame, double steering_ratio,
                  double* si);

// The frame's CRC against its profile (kOk for none/counter), and its counter (0 without one).
E2eFrameCheck check_e2e(const E2eBinding& e, const hal::CanFrame& frame, std::uint32_t* counter);
// Writes counter and CRC into a frame whose signals are already encoded (convert).
void protect_e2e(const E2eBinding& e, std::uint32_t counter, hal::CanFrame* frame);

// estimate --log --inputs: each frame of the car's layout that carries mapped inputs becomes the
// frames of dbc/sideslip.dbc that carry the same inputs (E2E-protected, yaw rate last), so the
// ECU application (run_ecu_offline) does sample assembly, staleness and triggering unchanged.
// A value the map marks unusable goes out as the invalid value, which the ECU rejects and counts.
// A protected car message ([e2e.*]) carries its own counter (mod 16) into the frames it becomes,
// and a frame whose CRC or length fails its profile goes out with a failing CRC: the ECU's E2E
// receivers then reject and count repeated counters, jumps and bad CRCs as on dbc/sideslip.dbc.
std::vector<canlog::LogFrame> transcode_to_bus_layout(const InputMap& map,
                                                      const std::vector<canlog::LogFrame>& frames,
                                                      const VehicleFile& v);

// estimate --log --inputs: transcode_to_bus_layout, run_ecu_offline, and the output frames given
// the map's [output] ID, as firmware::CarBusEcu sends them on the car's bus.
EcuRunResult run_ecu_on_car_bus(const InputMap& map, const std::vector<canlog::LogFrame>& frames,
                                const VehicleFile& v, const EcuRunOptions& o,
                                std::size_t transmit_lag);

struct MappedConvertResult {
  std::vector<canlog::LogFrame> frames;
  std::size_t saturated_values{0};  // values clamped to the car DBC's range or field
  // Per input (MappedInput): samples clamped and marked unusable in the frame as the layout marks
  // them (qualifier not valid_value, else the signal's GenSigInvalidValue), and samples clamped
  // that the layout has no way to mark (they go out as the clamped value).
  std::array<std::size_t, kMappedInputCount> flagged_samples{};
  std::array<std::size_t, kMappedInputCount> clamped_unflagged_samples{};
};

// convert --inputs: the text drive in the car's layout, one frame per mapped message and sample
// at the phase of its latest input (ConvertOptions). Signals the map does not name are zero.
// A value outside the layout's range is clamped and flagged as the ESC would (see
// MappedConvertResult), so decode_input refuses it.
MappedConvertResult convert_to_mapped_frames(const Dataset& d, const VehicleFile& v,
                                             const InputMap& map, const ConvertOptions& o = {});

}  // namespace sideslip::host
