#include "dbc/dbc_format.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace sideslip::dbc {

namespace {

// Shortest representation that parses back to the same double (fmt's default).
std::string num(double v) {
  return fmt::format("{}", v);
}

const char* order_name(ByteOrder o) {
  return o == ByteOrder::kLittleEndian ? "intel" : "motorola";
}

const char* type_name(ValueType t) {
  switch (t) {
    case ValueType::kFloat32:
      return "float";
    case ValueType::kFloat64:
      return "double";
    case ValueType::kInteger:
      break;
  }
  return "integer";
}

const char* role_name(MuxRole r) {
  switch (r) {
    case MuxRole::kMultiplexor:
      return "multiplexor";
    case MuxRole::kMultiplexed:
      return "multiplexed";
    case MuxRole::kMultiplexedMultiplexor:
      return "multiplexed_multiplexor";
    case MuxRole::kNone:
      break;
  }
  return "none";
}

std::string attribute_text(const AttributeValue& v) {
  return v.is_string ? json_string(v.text) : num(v.number);
}

std::string attributes_text(const Attributes& attrs) {
  std::string out;
  for (const auto& [name, value] : attrs) {
    out += fmt::format(" {}={}", name, attribute_text(value));
  }
  return out;
}

std::string attributes_json(const Attributes& attrs) {
  std::string out = "{";
  bool first = true;
  for (const auto& [name, value] : attrs) {
    out += fmt::format("{}{}:{}", first ? "" : ",", json_string(name), attribute_text(value));
    first = false;
  }
  return out + "}";
}

std::string values_json(const std::vector<ValueDescription>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += fmt::format("{}{{\"value\":{},\"description\":{}}}", i == 0 ? "" : ",", values[i].value,
                       json_string(values[i].description));
  }
  return out + "]";
}

std::string values_text(const std::vector<ValueDescription>& values) {
  std::string out;
  for (const ValueDescription& v : values) {
    out += fmt::format(" {}={}", v.value, json_string(v.description));
  }
  return out;
}

std::string ranges_text(const ExtendedMux& e) {
  std::string out;
  for (std::size_t i = 0; i < e.ranges.size(); ++i) {
    out += fmt::format("{}{}-{}", i == 0 ? "" : ",", e.ranges[i].low, e.ranges[i].high);
  }
  return out;
}

std::string id_text(const Message& m) {
  return m.extended ? fmt::format("0x{:08X}", m.id) : fmt::format("0x{:03X}", m.id);
}

std::string cycle_time(const Database& db, const Message& m) {
  const double c = db.message_number(m, "GenMsgCycleTime", 0.0);
  return c > 0.0 ? num(c) : std::string();
}

}  // namespace

std::string json_string(const std::string& s) {
  std::string out = "\"";
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20U || c == 0x7FU) {
      out += fmt::format("\\u{:04x}", c);
    } else if (c < 0x80U) {
      out += static_cast<char>(c);
    } else {
      // Accept a well-formed UTF-8 sequence (no overlongs, no surrogates); else Latin-1.
      std::size_t n = 0;
      std::uint32_t cp = 0;
      if (c >= 0xC2U && c <= 0xDFU) {
        n = 1;
        cp = c & 0x1FU;
      } else if (c >= 0xE0U && c <= 0xEFU) {
        n = 2;
        cp = c & 0x0FU;
      } else if (c >= 0xF0U && c <= 0xF4U) {
        n = 3;
        cp = c & 0x07U;
      }
      bool ok = n > 0 && i + n < s.size();
      for (std::size_t k = 1; ok && k <= n; ++k) {
        const auto cc = static_cast<unsigned char>(s[i + k]);
        if ((cc & 0xC0U) != 0x80U) ok = false;
        cp = (cp << 6U) | (cc & 0x3FU);
      }
      if (ok) {
        const bool overlong = (n == 2 && cp < 0x800U) || (n == 3 && cp < 0x10000U);
        const bool invalid = (cp >= 0xD800U && cp <= 0xDFFFU) || cp > 0x10FFFFU;
        ok = !overlong && !invalid;
      }
      if (ok) {
        out.append(s, i, n + 1);
        i += n + 1;
        continue;
      }
      out += fmt::format("\\u{:04x}", c);  // Latin-1 byte as its code point
    }
    ++i;
  }
  return out + "\"";
}

std::string format_text(const Database& db) {
  std::string out;
  out += fmt::format("version {}\n", json_string(db.version));
  out += "nodes";
  for (const Node& n : db.nodes) out += " " + n.name;
  out += "\n";
  for (const ValueTable& vt : db.value_tables) {
    out += fmt::format("value table {}:{}\n", vt.name, values_text(vt.values));
  }
  if (!db.attributes.empty()) out += fmt::format("attributes{}\n", attributes_text(db.attributes));
  out += fmt::format("messages {}\n", db.messages.size());
  for (const Message& m : db.messages) {
    const std::string cycle = cycle_time(db, m);
    out += fmt::format("\n{} {} {} dlc={} cycle_time_ms={} transmitter={} signals={}\n", id_text(m),
                       m.name, m.extended ? "extended" : "standard", m.dlc,
                       cycle.empty() ? "-" : cycle, m.transmitter, m.signals.size());
    if (!m.attributes.empty())
      out += fmt::format("  attributes{}\n", attributes_text(m.attributes));
    for (const Signal& s : m.signals) {
      out += fmt::format(
          "  {} start_bit={} length={} {} {} {} factor={} offset={} range=[{}, {}] unit={} "
          "receivers=",
          s.name, s.start_bit, s.length, order_name(s.byte_order),
          s.is_signed ? "signed" : "unsigned", type_name(s.value_type), num(s.factor),
          num(s.offset), num(s.minimum), num(s.maximum), json_string(s.unit));
      for (std::size_t i = 0; i < s.receivers.size(); ++i) {
        out += (i == 0 ? "" : ",") + s.receivers[i];
      }
      out += "\n";
      if (s.mux_role != MuxRole::kNone) {
        out += fmt::format("    mux {}", role_name(s.mux_role));
        if (s.mux_role != MuxRole::kMultiplexor) out += fmt::format(" value={}", s.mux_value);
        out += "\n";
      }
      if (s.extended_mux) {
        out += fmt::format("    mux_values multiplexor={} ranges={}\n", s.extended_mux->multiplexor,
                           ranges_text(*s.extended_mux));
      }
      if (!s.value_descriptions.empty()) {
        out += fmt::format("    values{}\n", values_text(s.value_descriptions));
      }
      if (!s.attributes.empty())
        out += fmt::format("    attributes{}\n", attributes_text(s.attributes));
    }
  }
  return out;
}

const char* warning_kind_name(WarningKind kind) {
  switch (kind) {
    case WarningKind::kUndefinedReference:
      return "undefined_reference";
    case WarningKind::kAttribute:
      return "attribute";
    case WarningKind::kMultiplexing:
      return "multiplexing";
    case WarningKind::kIdFlags:
      return "id_flags";
    case WarningKind::kSignalOutsideMessage:
      return "signal_outside_message";
    case WarningKind::kUnknownKeyword:
      return "unknown_keyword";
    case WarningKind::kSyntax:
      break;
  }
  return "syntax";
}

std::string format_structure(const Database& db) {
  std::vector<const Message*> messages;
  for (const Message& m : db.messages) messages.push_back(&m);
  std::sort(messages.begin(), messages.end(), [](const Message* a, const Message* b) {
    return a->extended != b->extended ? !a->extended : a->id < b->id;
  });
  std::string out;
  for (const Message* m : messages) {
    out += fmt::format("message 0x{:X} {} {} dlc={}\n", m->id, m->extended ? "ext" : "std", m->name,
                       m->dlc);
    std::vector<const Signal*> signals;
    for (const Signal& s : m->signals) signals.push_back(&s);
    std::sort(signals.begin(), signals.end(), [](const Signal* a, const Signal* b) {
      return a->name != b->name ? a->name < b->name : a->start_bit < b->start_bit;
    });
    for (const Signal* s : signals) {
      std::string mux = "-";
      if (s->mux_role == MuxRole::kMultiplexor) mux = "M";
      if (s->mux_role == MuxRole::kMultiplexed) mux = fmt::format("m{}", s->mux_value);
      if (s->mux_role == MuxRole::kMultiplexedMultiplexor) mux = fmt::format("m{}M", s->mux_value);
      if (s->extended_mux) {
        mux += fmt::format("[{}:{}]", s->extended_mux->multiplexor, ranges_text(*s->extended_mux));
      }
      out += fmt::format("  signal {} start={} len={} {} {} factor={:.17g} offset={:.17g} mux={}\n",
                         s->name, s->start_bit, s->length, order_name(s->byte_order),
                         s->is_signed ? "signed" : "unsigned", s->factor, s->offset, mux);
    }
  }
  return out;
}

std::string format_json(const Database& db, const std::vector<ParseWarning>& warnings) {
  std::string out = "{";
  out += fmt::format("\"version\":{},\"nodes\":[", json_string(db.version));
  for (std::size_t i = 0; i < db.nodes.size(); ++i) {
    out += (i == 0 ? "" : ",") + json_string(db.nodes[i].name);
  }
  out += "],\"value_tables\":[";
  for (std::size_t i = 0; i < db.value_tables.size(); ++i) {
    out +=
        fmt::format("{}{{\"name\":{},\"values\":{}}}", i == 0 ? "" : ",",
                    json_string(db.value_tables[i].name), values_json(db.value_tables[i].values));
  }
  out += fmt::format("],\"attributes\":{},\"comment\":{},\"messages\":[",
                     attributes_json(db.attributes), json_string(db.comment));
  for (std::size_t mi = 0; mi < db.messages.size(); ++mi) {
    const Message& m = db.messages[mi];
    const std::string cycle = cycle_time(db, m);
    out += fmt::format(
        "{}{{\"id\":{},\"extended\":{},\"name\":{},\"dlc\":{},\"cycle_time_ms\":{},"
        "\"transmitter\":{},\"comment\":{},\"attributes\":{},\"signals\":[",
        mi == 0 ? "" : ",", m.id, m.extended, json_string(m.name), m.dlc,
        cycle.empty() ? "null" : cycle, json_string(m.transmitter), json_string(m.comment),
        attributes_json(m.attributes));
    for (std::size_t si = 0; si < m.signals.size(); ++si) {
      const Signal& s = m.signals[si];
      std::string receivers = "[";
      for (std::size_t i = 0; i < s.receivers.size(); ++i) {
        receivers += (i == 0 ? "" : ",") + json_string(s.receivers[i]);
      }
      receivers += "]";
      std::string mux = "null";
      if (s.mux_role != MuxRole::kNone || s.extended_mux) {
        mux = fmt::format(
            "{{\"role\":\"{}\",\"value\":{}", role_name(s.mux_role),
            s.mux_role == MuxRole::kMultiplexed || s.mux_role == MuxRole::kMultiplexedMultiplexor
                ? fmt::format("{}", s.mux_value)
                : std::string("null"));
        if (s.extended_mux) {
          mux += fmt::format(",\"extended\":{{\"multiplexor\":{},\"ranges\":[",
                             json_string(s.extended_mux->multiplexor));
          for (std::size_t i = 0; i < s.extended_mux->ranges.size(); ++i) {
            mux += fmt::format("{}[{},{}]", i == 0 ? "" : ",", s.extended_mux->ranges[i].low,
                               s.extended_mux->ranges[i].high);
          }
          mux += "]}";
        } else {
          mux += ",\"extended\":null";
        }
        mux += "}";
      }
      out += fmt::format(
          "{}{{\"name\":{},\"start_bit\":{},\"length\":{},\"byte_order\":\"{}\",\"signed\":{},"
          "\"value_type\":\"{}\",\"factor\":{},\"offset\":{},\"minimum\":{},\"maximum\":{},"
          "\"unit\":{},\"receivers\":{},\"multiplexing\":{},\"values\":{},\"comment\":{},"
          "\"attributes\":{}}}",
          si == 0 ? "" : ",", json_string(s.name), s.start_bit, s.length, order_name(s.byte_order),
          s.is_signed, type_name(s.value_type), num(s.factor), num(s.offset), num(s.minimum),
          num(s.maximum), json_string(s.unit), receivers, mux, values_json(s.value_descriptions),
          json_string(s.comment), attributes_json(s.attributes));
    }
    out += "]}";
  }
  out += "],\"warnings\":[";
  for (std::size_t i = 0; i < warnings.size(); ++i) {
    const ParseWarning& w = warnings[i];
    out += fmt::format("{}{{\"line\":{},\"column\":{},\"kind\":\"{}\",\"message\":{}}}",
                       i == 0 ? "" : ",", w.location.line, w.location.column,
                       warning_kind_name(w.kind), json_string(w.message));
  }
  out += "]}\n";
  return out;
}

int run_dbc_dump(const std::string& path, DumpMode mode, std::string* out, std::string* err) {
  const ParseResult r = parse_dbc_file(path);
  err->clear();
  if (mode != DumpMode::kJson || r.error) {
    for (const ParseWarning& w : r.warnings) *err += format_warning(path, w) + "\n";
  }
  if (r.error) {
    *err += format_error(path, *r.error) + "\n";
    return 1;
  }
  switch (mode) {
    case DumpMode::kJson:
      *out = format_json(*r.database, r.warnings);
      break;
    case DumpMode::kStructure:
      *out = format_structure(*r.database);
      break;
    case DumpMode::kText:
      *out = format_text(*r.database);
      break;
  }
  return 0;
}

}  // namespace sideslip::dbc
