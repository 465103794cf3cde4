// sideslip-dbcgen: DBC -> C++17 header of constexpr descriptors and typed encode/decode.
//
// Usage: sideslip-dbcgen INPUT.dbc OUTPUT.hpp [--namespace NS]   (default NS: sideslip::bus)
// Exit 0 on success; 1 with "file:line:column: message" on stderr for a parse or model error.
// Output depends only on the DBC contents and its file name (no paths, no time stamps), so the
// checked-in golden copy can be compared byte for byte.
//
// Model taken from the DBC: message ID/DLC, GenMsgCycleTime (ms), E2EDataId, and per signal
// the layout, factor/offset, [min|max] and the reserved invalid raw value GenSigInvalidValue
// (signal attribute; a signal without it has no invalid value). Not supported (error):
// multiplexed signals, float/double signals, CAN FD lengths that no frame can have.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <string>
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
  o += fmt::format("  static constexpr std::uint32_t kE2eDataId = 0x{:04X}U;\n",
                   whole_attribute(db, m, "E2EDataId"));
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
  o += "    *frame = f;\n    return status;\n  }\n};\n";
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
// CRC and alive counter are plain fields here: the E2E layer computes/checks them on the frame.
// SI conversion for the estimator: sideslip/hal/bus_units.hpp (degps_to_radps, kph_to_mps, ...).
// clang-format off
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/signal_codec.hpp"

)";
  o += fmt::format("namespace {} {{\n", ns);
  for (const Message& m : db.messages) emit_message(db, m, &o);
  o += fmt::format("\nconstexpr std::size_t kMessageCount = {}U;\n\n", db.messages.size());
  o += "template <typename F>\nconstexpr void for_each_message(F&& f) {\n";
  for (const Message& m : db.messages) o += fmt::format("  f({}{{}});\n", pascal(m.name));
  if (db.messages.empty()) o += "  (void)f;\n";
  o += "}\n\n";
  o += fmt::format("}}  // namespace {}\n", ns);
  return o;
}

std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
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
  std::ofstream out(output, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "sideslip-dbcgen: cannot write %s\n", output.c_str());
    return 1;
  }
  return 0;
}
