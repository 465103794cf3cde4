// sideslip-dbcgen: DBC -> C++17 header of constexpr descriptors and typed encode/decode.
//
// Usage: sideslip-dbcgen INPUT.dbc OUTPUT.hpp [--namespace NS]   (default NS: sideslip::bus)
// Exit 0 on success; 1 with "file:line:column: message" on stderr for a parse or model error.
// Output depends only on the DBC contents and its file name (no paths, no time stamps), so the
// checked-in golden copy can be compared byte for byte.
//
// Model taken from the DBC: message ID/DLC, GenMsgCycleTime (ms), E2EDataId, the E2E receiver
// policy (E2EMaxDeltaCounter, E2EMinOkFrames, E2ETimeoutCycles) and InputStaleCycles, and per
// signal the layout, factor/offset, [min|max] and the reserved invalid raw value GenSigInvalidValue
// (signal attribute; a signal without it has no invalid value). Not supported (error):
// multiplexed signals, float/double signals, CAN FD lengths that no frame can have.
//
// Two tables below extend the DBC with what the ECU needs and a DBC cannot say, and the generator
// emits both as code (so the firmware holds no per-message literals):
//   kE2eSignals  the E2E layout convention: a message with a non-zero E2EDataId carries its CRC
//                and alive counter in the signals named <Message>_<suffix> at the fixed places of
//                hal/e2e.hpp (checked; an error names the signal)
//   kInputMap    which signal feeds which estimator input, its conversion to SI, when a frame's
//                value must not be used (qualifier signals), and the message's role in the
//                10 ms cycle. One row per input; a new input or message is one more row.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "dbc/dbc_parser.hpp"

namespace {

using sideslip::dbc::Database;
using sideslip::dbc::Message;
using sideslip::dbc::Signal;

struct GenError {
  sideslip::dbc::Location location;
  std::string message;
};

// ---- E2E convention ------------------------------------------------------------------------
struct E2eSignalRule {
  const char* role;    // generated constant: kE2e<role>
  const char* suffix;  // signal name = <Message>_<suffix>
  std::uint32_t byte;  // hal/e2e.hpp layout: byte and bits the E2E layer reads
  std::uint32_t lsb;   // lowest bit in that byte
  std::uint32_t length;
};
constexpr E2eSignalRule kE2eSignals[] = {
    {"Crc", "CRC", 0U, 0U, 8U},               // kE2eCrcByte: CRC-8 SAE J1850
    {"Counter", "AliveCounter", 1U, 0U, 4U},  // low nibble of byte 1
};

// ---- Estimator input map --------------------------------------------------------------------
// A condition on one signal of the message, as C++ on its decoded field ({} = the field).
struct FieldCondition {
  const char* signal;
  const char* expression;
};
enum class InputRole { kTrigger, kCycleWitness, kPlain };
struct InputMapRow {
  const char* input;    // EstimatorInput enumerator (firmware/sample_assembler.hpp InputSignal
                        // order: the rows are in that order)
  const char* message;  // DBC message name
  const char* signal;   // DBC signal with the value
  const char* to_si;    // C++ giving the SI value: {value} = the signal's field, {ratio} = the
                        // steering ratio, {signal:Name} = the field of another signal Name
  std::vector<FieldCondition> reject;  // the value is not used when any holds (or status != ok)
  bool trigger;  // the cycle's last message: its accepted frame triggers the estimator step
};
// Other inputs with the trigger's cycle time are cycle witnesses (a second frame of one since
// the last step proves that the trigger was missed); the rest are plain (e.g. the 20 ms speed).
const std::vector<InputMapRow>& input_map() {
  static const std::vector<InputMapRow> rows = {
      {"kYawRate",
       "ESC_YawRate",
       "YawRate",
       "hal::degps_to_radps({value})",
       {{"YawRateQualifier", "{} != 0U"}},
       true},
      {"kLateralAccel", "ESC_LateralAccel", "LateralAccel", "{value}", {}, false},
      // Hand-wheel angle -> road-wheel angle through the steering ratio.
      {"kSteeringAngle",
       "SAS_SteeringAngle",
       "SteeringAngle",
       "hal::deg_to_rad({value}) / {ratio}",
       {{"SteeringAngleCalibrated", "!{}"}},
       false},
      // Reverse driving is outside the model: treated as not fusable (speed 0); direction
      // "Invalid" rejects the frame.
      {"kSpeed",
       "ESC_VehicleSpeed",
       "VehicleSpeed",
       "{signal:VehicleDirection} == 2U ? Scalar(0) : hal::kph_to_mps({value})",
       {{"VehicleDirection", "{} == 3U"}},
       false},
  };
  return rows;
}

bool is_upper(char c) {
  return c >= 'A' && c <= 'Z';
}
bool is_lower(char c) {
  return c >= 'a' && c <= 'z';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
char to_lower(char c) {
  return is_upper(c) ? static_cast<char>(c - 'A' + 'a') : c;
}
char to_upper(char c) {
  return is_lower(c) ? static_cast<char>(c - 'a' + 'A') : c;
}

// Words of a DBC name: split at '_' and camel-case humps ("ESC_YawRate" -> ESC, Yaw, Rate).
std::vector<std::string> words(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '_') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
      continue;
    }
    if (!cur.empty() && is_upper(c)) {
      const char prev = name[i - 1];
      const bool next_lower = i + 1 < name.size() && is_lower(name[i + 1]);
      if (is_lower(prev) || is_digit(prev) || (is_upper(prev) && next_lower)) {
        out.push_back(cur);
        cur.clear();
      }
    }
    cur.push_back(c);
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string snake(const std::string& name) {
  std::string out;
  for (const std::string& w : words(name)) {
    if (!out.empty()) out += '_';
    for (const char c : w) out += to_lower(c);
  }
  return out;
}

std::string pascal(const std::string& name) {
  std::string out;
  for (const std::string& w : words(name)) {
    for (std::size_t i = 0; i < w.size(); ++i) out += i == 0 ? to_upper(w[i]) : to_lower(w[i]);
  }
  return out;
}

// Unit suffix for field names (standards: units in names): deg/s -> degps, m/s^2 -> mps2.
std::string unit_suffix(const std::string& unit) {
  if (unit.empty()) return "";
  if (unit == "deg/s") return "degps";
  if (unit == "m/s^2" || unit == "m/s2") return "mps2";
  if (unit == "km/h") return "kph";
  if (unit == "m/s") return "mps";
  if (unit == "rad/s") return "radps";
  if (unit == "%") return "pct";
  std::string out;
  for (const char c : unit) {
    if (is_lower(c) || is_upper(c) || is_digit(c)) {
      out += to_lower(c);
    } else if (c == '/') {
      out += "p";
    }
  }
  return out;
}

// Shortest round-trip decimal, always a floating literal.
std::string double_literal(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string int64_literal(std::int64_t v) {
  if (v == std::numeric_limits<std::int64_t>::min()) return "(-9223372036854775807LL - 1)";
  return fmt::format("{}LL", v);
}

// C++ type of a signal's field.
std::string field_type(const Signal& s) {
  const bool integral = s.factor == 1.0 && s.offset == 0.0;
  if (!integral) return "Scalar";
  if (s.length == 1U && !s.is_signed) return "bool";
  const unsigned bits =
      s.length <= 8U ? 8U : (s.length <= 16U ? 16U : (s.length <= 32U ? 32U : 64U));
  return fmt::format("std::{}int{}_t", s.is_signed ? "" : "u", bits);
}

struct SignalGen {
  const Signal* signal{nullptr};
  std::string base;        // snake_case name without the message prefix
  std::string field;       // base + unit suffix
  std::string descriptor;  // kPascal
  std::string type;
  bool has_invalid{false};
  std::int64_t invalid_raw{0};
};

const char* kInvalidAttribute = "GenSigInvalidValue";

std::vector<SignalGen> plan_signals(const Message& m) {
  std::vector<SignalGen> out;
  std::set<std::string> used;
  for (const Signal& s : m.signals) {
    if (s.mux_role != sideslip::dbc::MuxRole::kNone || s.extended_mux) {
      throw GenError{s.location, fmt::format("signal '{}': multiplexed signals are not supported "
                                             "by the generator",
                                             s.name)};
    }
    if (s.value_type != sideslip::dbc::ValueType::kInteger) {
      throw GenError{s.location, fmt::format("signal '{}': float/double signals are not "
                                             "supported by the generator",
                                             s.name)};
    }
    if (s.factor == 0.0) {
      throw GenError{s.location, fmt::format("signal '{}': factor 0", s.name)};
    }
    SignalGen g;
    g.signal = &s;
    std::string stripped = s.name;
    const std::string prefix = m.name + "_";
    if (stripped.size() > prefix.size() && stripped.compare(0, prefix.size(), prefix) == 0) {
      stripped = stripped.substr(prefix.size());
    }
    g.base = snake(stripped);
    const std::string suffix = unit_suffix(s.unit);
    g.field = suffix.empty() ? g.base : g.base + "_" + suffix;
    g.descriptor = "k" + pascal(stripped);
    g.type = field_type(s);
    if (g.base.empty() || is_digit(g.base[0]) || !used.insert(g.field).second ||
        !used.insert(g.descriptor).second) {
      throw GenError{s.location,
                     fmt::format("signal '{}': generated name '{}' is empty, starts with a digit "
                                 "or clashes",
                                 s.name, g.field)};
    }
    const auto it = s.attributes.find(kInvalidAttribute);
    if (it != s.attributes.end()) {
      const double v = it->second.number;
      if (it->second.is_string || v != std::floor(v) || v < -9.2233720368547758e18 ||
          v >= 9.2233720368547758e18) {
        throw GenError{s.location, fmt::format("signal '{}': {} must be an integer", s.name,
                                               kInvalidAttribute)};
      }
      g.has_invalid = true;
      g.invalid_raw = static_cast<std::int64_t>(v);
    }
    out.push_back(std::move(g));
  }
  return out;
}

std::string comment_line(const std::string& text) {
  std::string out;
  for (const char c : text) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

std::uint32_t whole_attribute(const Database& db, const Message& m, const char* name) {
  const double v = db.message_number(m, name, 0.0);
  if (v < 0.0 || v > 4294967295.0 || v != std::floor(v)) {
    throw GenError{m.location,
                   fmt::format("message '{}': {} must be a non-negative integer", m.name, name)};
  }
  return static_cast<std::uint32_t>(v);
}

const SignalGen* find_gen(const std::vector<SignalGen>& sigs, const std::string& name) {
  for (const SignalGen& g : sigs) {
    if (g.signal->name == name) return &g;
  }
  return nullptr;
}

// Byte and lowest bit of a signal inside one byte, or false when it spans bytes.
bool byte_position(const Signal& s, std::uint32_t* byte, std::uint32_t* lsb) {
  const std::uint32_t in_byte = s.start_bit % 8U;
  *byte = s.start_bit / 8U;
  if (s.byte_order == sideslip::dbc::ByteOrder::kLittleEndian) {
    *lsb = in_byte;  // Intel: the start bit is the LSB
    return in_byte + s.length <= 8U;
  }
  if (in_byte + 1U < s.length) return false;  // Motorola: the start bit is the MSB
  *lsb = in_byte + 1U - s.length;
  return true;
}

// A message attribute (its value, else the DBC's BA_DEF_DEF_ default) that must be an integer
// in lo..hi; an error names the message and the attribute.
std::uint32_t ranged_attribute(const Database& db, const Message& m, const char* name,
                               std::uint32_t lo, std::uint32_t hi) {
  const double v = db.message_number(m, name, -1.0);
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi) || v != std::floor(v)) {
    throw GenError{m.location, fmt::format("message '{}': {} must be an integer in {}..{} (BA_ "
                                           "or its BA_DEF_DEF_ default)",
                                           m.name, name, lo, hi)};
  }
  return static_cast<std::uint32_t>(v);
}

// E2E constants: the CRC and counter descriptors the E2E layer uses (hal/e2e.hpp), and the
// receiver's policy (hal::E2eConfig) from the message's attributes.
void emit_e2e(const Database& db, const Message& m, std::uint32_t data_id,
              const std::vector<SignalGen>& sigs, std::string* out) {
  std::string& o = *out;
  o += fmt::format("  static constexpr bool kE2eProtected = {};  // E2EDataId {}\n", data_id != 0U,
                   data_id != 0U ? "set" : "0: not protected");
  if (data_id == 0U) return;
  for (const E2eSignalRule& rule : kE2eSignals) {
    const std::string name = m.name + "_" + rule.suffix;
    const SignalGen* g = find_gen(sigs, name);
    if (g == nullptr) {
      throw GenError{m.location, fmt::format("message '{}': E2EDataId {} needs the E2E signal "
                                             "'{}' (byte {}, bits {}..{})",
                                             m.name, data_id, name, rule.byte, rule.lsb,
                                             rule.lsb + rule.length - 1U)};
    }
    std::uint32_t byte = 0;
    std::uint32_t lsb = 0;
    if (g->signal->length != rule.length || g->signal->is_signed ||
        !byte_position(*g->signal, &byte, &lsb) || byte != rule.byte || lsb != rule.lsb) {
      throw GenError{g->signal->location,
                     fmt::format("signal '{}': the E2E layer reads it as {} unsigned bits at byte "
                                 "{}, bit {} (hal/e2e.hpp)",
                                 name, rule.length, rule.byte, rule.lsb)};
    }
    o += fmt::format("  static constexpr const char* kE2e{}Signal = \"{}\";\n", rule.role, name);
    o += fmt::format("  static constexpr const hal::SignalDescriptor& kE2e{} = {};\n", rule.role,
                     g->descriptor);
  }
  // Counter increments accepted (lost frames + 1), good frames before valid, and the silence
  // (in cycles of this message) that is a timeout: hal::E2eConfig's range.
  o += fmt::format("  static constexpr std::uint8_t kE2eMaxDeltaCounter = {}U;\n",
                   ranged_attribute(db, m, "E2EMaxDeltaCounter", 1U, 14U));
  o += fmt::format("  static constexpr std::uint8_t kE2eMinOkFrames = {}U;\n",
                   ranged_attribute(db, m, "E2EMinOkFrames", 1U, 255U));
  o += fmt::format("  static constexpr std::uint8_t kE2eTimeoutCycles = {}U;\n",
                   ranged_attribute(db, m, "E2ETimeoutCycles", 1U, 255U));
  o += fmt::format("  static constexpr std::uint8_t kE2eMaxErrorsWhileValid = {}U;\n",
                   ranged_attribute(db, m, "E2EMaxErrorsWhileValid", 0U, 255U));
}

const InputMapRow* input_row(const Message& m) {
  for (const InputMapRow& row : input_map()) {
    if (m.name == row.message) return &row;
  }
  return nullptr;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

const InputMapRow& trigger_row(const Database& db) {
  const InputMapRow* trigger = nullptr;
  for (const InputMapRow& row : input_map()) {
    if (row.trigger) trigger = &row;
  }
  if (trigger == nullptr) {
    throw GenError{{}, "input map: no trigger message"};
  }
  bool found = false;
  for (const Message& m : db.messages) found = found || m.name == trigger->message;
  if (!found) {
    throw GenError{
        {}, fmt::format("input map: trigger message '{}' is not in the DBC", trigger->message)};
  }
  return *trigger;
}

// The estimator input of an input message: role, and the SI value of a decoded frame.
void emit_input(const Database& db, const Message& m, const std::vector<SignalGen>& sigs,
                std::string* out) {
  const InputMapRow* row = input_row(m);
  if (row == nullptr) return;
  const SignalGen* value = find_gen(sigs, row->signal);
  if (value == nullptr || value->type != "Scalar") {
    throw GenError{m.location, fmt::format("input map: message '{}' has no scaled signal '{}' "
                                           "for input {}",
                                           m.name, row->signal, row->input)};
  }
  const InputMapRow& trigger = trigger_row(db);
  std::string role = "kPlain";
  if (row->trigger) {
    role = "kTrigger";
  } else {
    for (const Message& t : db.messages) {
      if (t.name == trigger.message &&
          whole_attribute(db, t, "GenMsgCycleTime") == whole_attribute(db, m, "GenMsgCycleTime")) {
        role = "kCycleWitness";
      }
    }
  }
  std::string reject = fmt::format("v.{}_status != hal::SignalStatus::kOk", value->base);
  for (const FieldCondition& c : row->reject) {
    const SignalGen* g = find_gen(sigs, c.signal);
    if (g == nullptr) {
      throw GenError{m.location,
                     fmt::format("input map: message '{}' has no signal '{}'", m.name, c.signal)};
    }
    reject += " || " + replace_all(c.expression, "{}", "v." + g->field);
  }
  std::string si = replace_all(row->to_si, "{value}", "v." + value->field);
  const bool uses_ratio = si.find("{ratio}") != std::string::npos;
  si = replace_all(si, "{ratio}", "steering_ratio");
  for (std::size_t at = si.find("{signal:"); at != std::string::npos; at = si.find("{signal:")) {
    const std::size_t end = si.find('}', at);
    const std::string name = si.substr(at + 8, end - at - 8);
    const SignalGen* g = find_gen(sigs, name);
    if (g == nullptr) {
      throw GenError{m.location,
                     fmt::format("input map: message '{}' has no signal '{}'", m.name, name)};
    }
    si.replace(at, end - at + 1, "v." + g->field);
  }
  std::string& o = *out;
  o +=
      fmt::format("\n  // Estimator input (sideslip-dbcgen input map): {} -> EstimatorInput::{}.\n",
                  row->signal, row->input);
  o += fmt::format("  static constexpr EstimatorInput kInput = EstimatorInput::{};\n", row->input);
  o += fmt::format("  static constexpr InputRole kInputRole = InputRole::{};\n", role);
  o += "  // The input is stale once its last accepted value is this many cycles of M old.\n";
  o += fmt::format("  static constexpr std::uint32_t kStaleCycles = {}U;\n",
                   ranged_attribute(db, m, "InputStaleCycles", 1U, 255U));
  o += "  // The SI value for the estimator in *si, or false when this frame's value must not be "
       "used.\n";
  o += "  template <typename Scalar>\n";
  o += fmt::format(
      "  static constexpr bool to_input(const Values<Scalar>& v, Scalar {}, Scalar* "
      "si) {{\n",
      uses_ratio ? "steering_ratio" : "/*steering_ratio*/");
  o += fmt::format("    if ({}) return false;\n", reject);
  o += fmt::format("    *si = {};\n", si);
  o += "    return true;\n  }\n";
}

void emit_message(const Database& db, const Message& m, std::string* out) {
  const std::vector<SignalGen> sigs = plan_signals(m);
  const std::string type = pascal(m.name);
  if (m.dlc > 8U && m.dlc != 12U && m.dlc != 16U && m.dlc != 20U && m.dlc != 24U && m.dlc != 32U &&
      m.dlc != 48U && m.dlc != 64U) {
    throw GenError{m.location,
                   fmt::format("message '{}': DLC {} is not a CAN FD frame length", m.name, m.dlc)};
  }
  std::string& o = *out;
  o += fmt::format("\n// {} (0x{:X}{}), sent by {}. {}\n", m.name, m.id,
                   m.extended ? ", extended" : "", m.transmitter, comment_line(m.comment));
  o += fmt::format("struct {} {{\n", type);
  o += fmt::format("  static constexpr const char* kName = \"{}\";\n", m.name);
  o += fmt::format("  static constexpr std::uint32_t kId = 0x{:X}U;\n", m.id);
  o += fmt::format("  static constexpr bool kExtended = {};\n", m.extended);
  o += fmt::format("  static constexpr std::uint32_t kDlc = {}U;\n", m.dlc);
  o += fmt::format("  static constexpr std::uint32_t kCycleTimeMs = {}U;\n",
                   whole_attribute(db, m, "GenMsgCycleTime"));
  const std::uint32_t data_id = whole_attribute(db, m, "E2EDataId");
  o += fmt::format("  static constexpr std::uint32_t kE2eDataId = 0x{:04X}U;\n", data_id);
  o += "\n";
  for (const SignalGen& g : sigs) {
    const Signal& s = *g.signal;
    o += fmt::format(
        "  static constexpr hal::SignalDescriptor {} = hal::make_signal(\"{}\", {{{}U, {}U, "
        "hal::ByteOrder::{}, {}}}, {}, {}, {}, {}, {}, {});\n",
        g.descriptor, s.name, s.start_bit, s.length,
        s.byte_order == sideslip::dbc::ByteOrder::kLittleEndian ? "kLittleEndian" : "kBigEndian",
        s.is_signed, double_literal(s.factor), double_literal(s.offset), double_literal(s.minimum),
        double_literal(s.maximum), g.has_invalid, int64_literal(g.invalid_raw));
  }
  o += fmt::format("  static constexpr std::size_t kSignalCount = {}U;\n", sigs.size());
  if (sigs.empty()) {
    o += "  static constexpr hal::SignalDescriptor kSignals[1] = {};  // none (array needs 1)\n";
  } else {
    o += "  static constexpr hal::SignalDescriptor kSignals[kSignalCount] = {";
    for (std::size_t i = 0; i < sigs.size(); ++i) o += (i == 0 ? "" : ", ") + sigs[i].descriptor;
    o += "};\n";
  }
  emit_e2e(db, m, data_id, sigs, &o);
  o += "\n  // Physical values in bus units; each signal has a status (see hal::SignalStatus).\n";
  o += "  template <typename Scalar>\n  struct Values {\n";
  for (const SignalGen& g : sigs) {
    const Signal& s = *g.signal;
    o += fmt::format("    {} {}{{}};  // {}{}{}, [{}, {}]{}\n", g.type, g.field, s.name,
                     s.unit.empty() ? "" : ", ", s.unit, fmt::format("{}", s.minimum),
                     fmt::format("{}", s.maximum),
                     g.has_invalid ? fmt::format(", invalid raw {}", g.invalid_raw) : "");
    o += fmt::format("    hal::SignalStatus {}_status{{hal::SignalStatus::kOk}};\n", g.base);
  }
  o += "  };\n\n";
  o += "  template <typename Scalar>\n";
  o += "  static constexpr hal::DecodeStatus decode(const hal::CanFrame& frame, Values<Scalar>* "
       "out) {\n";
  o += "    if (out == nullptr) return hal::DecodeStatus::kNullArgument;\n";
  o +=
      "    const hal::DecodeStatus frame_status = hal::check_frame(frame, kId, kExtended, kDlc);\n";
  o += "    if (frame_status != hal::DecodeStatus::kOk) return frame_status;\n";
  o += "    bool all_ok = true;\n";
  for (const SignalGen& g : sigs) {
    const bool integral = g.type != "Scalar";
    o += fmt::format("    out->{}_status = hal::{}({}, frame.data, kDlc, &out->{});\n", g.base,
                     integral ? "decode_integer" : "decode_signal", g.descriptor, g.field);
    o += fmt::format("    all_ok = all_ok && out->{}_status == hal::SignalStatus::kOk;\n", g.base);
  }
  o += "    return all_ok ? hal::DecodeStatus::kOk : hal::DecodeStatus::kSignalNotOk;\n  }\n\n";
  o += "  // A signal whose status is kInvalid is sent as its invalid value; others are encoded.\n";
  o += "  template <typename Scalar>\n";
  o += "  static constexpr hal::EncodeStatus encode(const Values<Scalar>& in, hal::CanFrame* "
       "frame) {\n";
  o += "    if (frame == nullptr) return hal::EncodeStatus::kNullArgument;\n";
  o += "    hal::CanFrame f{};\n";
  o += "    f.id = kId;\n    f.extended = kExtended;\n    f.fd = kDlc > hal::kCanMaxPayload;\n";
  o += "    f.len = static_cast<std::uint8_t>(kDlc);\n";
  o += "    hal::EncodeStatus status = hal::EncodeStatus::kOk;\n";
  for (const SignalGen& g : sigs) {
    const bool integral = g.type != "Scalar";
    o += fmt::format(
        "    status = hal::fold_encode(status, hal::{}({}, in.{}, in.{}_status, f.data, "
        "kDlc));\n",
        integral ? "encode_integer" : "encode_signal", g.descriptor, g.field, g.base);
  }
  o += "    if (status == hal::EncodeStatus::kRejected) return status;\n";
  o += "    *frame = f;\n    return status;\n  }\n";
  emit_input(db, m, sigs, &o);
  o += "};\n";
}

std::string generate(const Database& db, const std::string& source_name, const std::string& ns) {
  std::string o;
  o += fmt::format("// Generated by sideslip-dbcgen from {} -- do not edit; edit the DBC.\n",
                   source_name);
  o += R"(//
// The build regenerates this header (CMake target sideslip_dbc_generate). A checked-in golden
// copy (tests/dbc/golden/sideslip_dbc.hpp) must match byte for byte; after changing the DBC or
// the generator refresh it with:  cmake --build build/dev --target sideslip_dbc_refresh_golden
//
// API (per message struct M; heap-free, exception-free, constexpr; Scalar = float or double):
//   M::kName, kId, kExtended, kDlc, kCycleTimeMs, kE2eDataId      message constants
//   M::k<Signal>, M::kSignals[M::kSignalCount]                    hal::SignalDescriptor
//   M::Values<Scalar>        one field per signal in BUS units (deg/s, deg, km/h, m/s^2; the
//                            unit is in the name) + <signal>_status (hal::SignalStatus);
//                            integer signals (factor 1, offset 0) are bool/std::uintN_t
//   M::decode<Scalar>(const hal::CanFrame&, M::Values<Scalar>*) -> hal::DecodeStatus
//   M::encode<Scalar>(const M::Values<Scalar>&, hal::CanFrame*) -> hal::EncodeStatus
//   for_each_message(f)      calls f(M{}) for every message, in DBC order
//   M::kE2eProtected, kE2eCrc, kE2eCounter (+ kE2e*Signal names)  E2E layout (hal/e2e.hpp)
//   M::kE2eMaxDeltaCounter, kE2eMinOkFrames, kE2eTimeoutCycles,     E2E receiver policy
//     kE2eMaxErrorsWhileValid
//   M::kInput, kInputRole, to_input(values, steering_ratio, &si)   estimator input of M
//   M::kStaleCycles                                                staleness limit, cycles of M
//   for_each_input_message(f) calls f(M{}) for every input message, in EstimatorInput order
// CRC and alive counter are plain fields here: the E2E layer computes/checks them on the frame.
// SI conversion for the estimator: sideslip/hal/bus_units.hpp (degps_to_radps, kph_to_mps, ...).
// clang-format off
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/signal_codec.hpp"

)";
  o += fmt::format("namespace {} {{\n", ns);
  o += "\n// Estimator inputs, in the order of firmware/sample_assembler.hpp's InputSignal.\n";
  o += "enum class EstimatorInput : std::uint8_t {\n";
  for (std::size_t i = 0; i < input_map().size(); ++i) {
    o += fmt::format("  {} = {},\n", input_map()[i].input, i);
  }
  o += "};\n";
  o += fmt::format("constexpr std::size_t kEstimatorInputCount = {}U;\n", input_map().size());
  o += "// kTrigger: its accepted frame ends the cycle (estimator step). kCycleWitness: same cycle "
       "time;\n// a second frame since the last step proves the trigger was missed. kPlain: "
       "neither.\n";
  o += "enum class InputRole : std::uint8_t { kTrigger, kCycleWitness, kPlain };\n";
  // Two messages whose names give one struct name (ESP and Esp, or a repeated BO_ name) would
  // be a header that does not compile: named here instead.
  for (std::size_t i = 0; i < db.messages.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (pascal(db.messages[i].name) == pascal(db.messages[j].name)) {
        throw GenError{
            db.messages[i].location,
            fmt::format("message '{}': its struct name {} is also message '{}''s",
                        db.messages[i].name, pascal(db.messages[i].name), db.messages[j].name)};
      }
    }
  }
  for (const Message& m : db.messages) emit_message(db, m, &o);
  o += fmt::format("\nconstexpr std::size_t kMessageCount = {}U;\n\n", db.messages.size());
  o += "template <typename F>\nconstexpr void for_each_message(F&& f) {\n";
  for (const Message& m : db.messages) o += fmt::format("  f({}{{}});\n", pascal(m.name));
  if (db.messages.empty()) o += "  (void)f;\n";
  o += "}\n\n";
  o += "// Calls f(M{}) for every message that feeds an estimator input, in input order.\n";
  o += "template <typename F>\nconstexpr void for_each_input_message(F&& f) {\n";
  // A DBC without any input message (another bus) gets none; one with some must have all.
  std::size_t present = 0;
  for (const InputMapRow& row : input_map()) {
    for (const Message& m : db.messages) present += m.name == row.message ? 1U : 0U;
  }
  for (const InputMapRow& row : input_map()) {
    if (present == 0U) break;
    bool found = false;
    for (const Message& m : db.messages) found = found || m.name == row.message;
    if (!found) {
      throw GenError{{},
                     fmt::format("input map: message '{}' (input {}) is not in the DBC",
                                 row.message, row.input)};
    }
    o += fmt::format("  f({}{{}});\n", pascal(row.message));
  }
  if (present == 0U) o += "  (void)f;\n";
  o += "}\n\n";
  o += fmt::format("}}  // namespace {}\n", ns);
  return o;
}

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Identifiers joined by "::" (a leading "::" allowed): what `namespace NS {` accepts.
bool valid_namespace(const std::string& ns) {
  std::size_t i = ns.rfind("::", 0) == 0 ? 2 : 0;
  if (i >= ns.size()) return false;
  for (;;) {
    const auto ident_char = [](char c, bool first) {
      return c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
             (!first && c >= '0' && c <= '9');
    };
    if (i >= ns.size() || !ident_char(ns[i], true)) return false;
    while (i < ns.size() && ident_char(ns[i], false)) ++i;
    if (i == ns.size()) return true;
    if (ns.compare(i, 2, "::") != 0) return false;
    i += 2;
  }
}

int usage() {
  std::fprintf(stderr, "usage: sideslip-dbcgen INPUT.dbc OUTPUT.hpp [--namespace NS]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string ns = "sideslip::bus";
  std::vector<std::string> positional;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--namespace" && i + 1 < args.size()) {
      ns = args[++i];
    } else if (!args[i].empty() && args[i][0] == '-') {
      return usage();
    } else {
      positional.push_back(args[i]);
    }
  }
  if (positional.size() != 2) return usage();
  const std::string& input = positional[0];
  const std::string& output = positional[1];
  if (!valid_namespace(ns)) {
    std::fprintf(stderr,
                 "sideslip-dbcgen: option --namespace: '%s' is not a C++ namespace (identifiers "
                 "joined by ::)\n",
                 ns.c_str());
    return 2;
  }
  {
    std::error_code ec;
    if (std::filesystem::equivalent(input, output, ec) && !ec) {
      std::fprintf(stderr, "sideslip-dbcgen: %s is the input DBC as well: nothing written\n",
                   output.c_str());
      return 2;
    }
  }
  const sideslip::dbc::ParseResult r = sideslip::dbc::parse_dbc_file(input);
  if (r.error) {
    std::fprintf(stderr, "%s\n", sideslip::dbc::format_error(input, *r.error).c_str());
    return 1;
  }
  // The parser reads such a signal with a warning; generated code must never address it.
  for (const sideslip::dbc::ParseWarning& w : r.warnings) {
    if (w.kind == sideslip::dbc::WarningKind::kSignalOutsideMessage) {
      std::fprintf(stderr, "%s\n",
                   sideslip::dbc::format_error(input, {w.location, w.message}).c_str());
      return 1;
    }
  }
  std::string text;
  try {
    text = generate(*r.database, base_name(input), ns);
  } catch (const GenError& e) {
    std::fprintf(stderr, "%s\n",
                 sideslip::dbc::format_error(input, {e.location, e.message}).c_str());
    return 1;
  }
  // Beside the output under a name of its own, renamed onto it when complete: a failed write
  // keeps the previous header (the build would otherwise see a truncated one as up to date).
  const std::string tmp = output + ".dbcgen-tmp." + std::to_string(static_cast<long>(::getpid()));
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  std::error_code ec;
  if (out) std::filesystem::rename(tmp, output, ec);
  if (!out || ec) {
    std::filesystem::remove(tmp, ec);
    std::fprintf(stderr, "sideslip-dbcgen: cannot write %s\n", output.c_str());
    return 1;
  }
  return 0;
}
