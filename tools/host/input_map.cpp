#include "host/input_map.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "dbc/dbc_parser.hpp"
#include "host/errors.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/bus_units.hpp"
#include "sideslip/hal/e2e.hpp"
#include "sideslip/hal/e2e_autosar.hpp"

namespace sideslip::host {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandardGravity = 9.80665;  // m/s^2 per g

enum class Dimension : std::uint8_t { kAngularRate, kAcceleration, kAngle, kSpeed };

struct Unit {
  const char* name;
  Dimension dimension;
  double si_per_unit;
};

// Units by name (compared case-insensitively).
constexpr Unit kUnits[] = {
    {"deg/s", Dimension::kAngularRate, kPi / 180.0},
    {"rad/s", Dimension::kAngularRate, 1.0},
    {"m/s^2", Dimension::kAcceleration, 1.0},
    {"g", Dimension::kAcceleration, kStandardGravity},
    {"km/h", Dimension::kSpeed, 1.0 / 3.6},
    {"m/s", Dimension::kSpeed, 1.0},
    {"mph", Dimension::kSpeed, 0.44704},
    {"deg", Dimension::kAngle, kPi / 180.0},
    {"rad", Dimension::kAngle, 1.0},
};

const char* dimension_name(Dimension d) {
  switch (d) {
    case Dimension::kAngularRate:
      return "an angular rate (deg/s, rad/s)";
    case Dimension::kAcceleration:
      return "an acceleration (m/s^2, g)";
    case Dimension::kAngle:
      return "an angle (deg, rad)";
    case Dimension::kSpeed:
      return "a speed (km/h, m/s, mph)";
  }
  return "";
}

struct InputSpec {
  const char* table;
  Dimension dimension;
};
constexpr InputSpec kInputs[kMappedInputCount] = {
    {"yaw_rate", Dimension::kAngularRate},
    {"lateral_accel", Dimension::kAcceleration},
    {"steering_angle", Dimension::kAngle},
    {"speed", Dimension::kSpeed},
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

const Unit* find_unit(const std::string& name) {
  const std::string l = lower(name);
  for (const Unit& u : kUnits) {
    if (l == u.name) return &u;
  }
  return nullptr;
}

// Resolves one table of the map; every error names map:line and the DBC.
class Resolver {
 public:
  Resolver(const std::string& map_path, const std::string& dbc_path, const dbc::Database& db)
      : map_(map_path), dbc_(dbc_path), db_(db) {}

  [[noreturn]] void fail(const toml::node& at, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {} (DBC {})", map_, at.source().begin.line, what, dbc_));
  }

  std::string string_key(const toml::table& t, const std::string& table, const char* key,
                         bool required) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) fail(t, fmt::format("[{}]: missing key '{}'", table, key));
      return {};
    }
    if (!n->is_string()) fail(*n, fmt::format("[{}]: key '{}' must be a string", table, key));
    return std::string(*n->value<std::string>());
  }

  std::int64_t integer_key(const toml::table& t, const std::string& table, const char* key,
                           std::int64_t fallback) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return fallback;
    if (!n->is_integer()) fail(*n, fmt::format("[{}]: key '{}' must be an integer", table, key));
    return *n->value<std::int64_t>();
  }

  bool bool_key(const toml::table& t, const std::string& table, const char* key) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) return false;
    if (!n->is_boolean()) fail(*n, fmt::format("[{}]: key '{}' must be true or false", table, key));
    return *n->value<bool>();
  }

  const dbc::Message& message(const toml::table& t, const std::string& table) const {
    const toml::node* n = t.get("message");
    if (n == nullptr) fail(t, fmt::format("[{}]: missing key 'message'", table));
    const dbc::Message* m = nullptr;
    std::string label;
    if (n->is_integer()) {
      const std::int64_t id = *n->value<std::int64_t>();
      label = fmt::format("0x{:X}", id);
      if (id >= 0 && id <= 0x1FFFFFFF) m = by_id(static_cast<std::uint32_t>(id));
    } else if (n->is_string()) {
      label = *n->value<std::string>();
      m = lookup(label);
    } else {
      fail(*n, fmt::format("[{}]: key 'message' must be a name or an ID", table));
    }
    if (m == nullptr) fail(*n, fmt::format("[{}]: message '{}' is not in the DBC", table, label));
    return *m;
  }

  // A message by name or by ID written as "0x101".
  const dbc::Message* lookup(const std::string& label) const {
    if (label.size() > 2 && label[0] == '0' && (label[1] == 'x' || label[1] == 'X')) {
      std::uint32_t id = 0;
      std::istringstream is(label.substr(2));
      return is >> std::hex >> id && is.eof() ? by_id(id) : nullptr;
    }
    for (const dbc::Message& cand : db_.messages) {
      if (cand.name == label) return &cand;
    }
    return nullptr;
  }

  MappedSignal signal(const toml::node& at, const std::string& table, const dbc::Message& m,
                      const std::string& name) const {
    const dbc::Signal* s = m.find_signal(name);
    if (s == nullptr) {
      fail(at, fmt::format("[{}]: message '{}' has no signal '{}'", table, m.name, name));
    }
    if (!s->fits_message || s->value_type != dbc::ValueType::kInteger ||
        s->mux_role == dbc::MuxRole::kMultiplexed ||
        s->mux_role == dbc::MuxRole::kMultiplexedMultiplexor) {
      fail(at, fmt::format("[{}]: signal '{}.{}' cannot be mapped (multiplexed, IEEE float or "
                           "outside the message's DLC)",
                           table, m.name, name));
    }
    MappedSignal out;
    out.name = s->name;
    hal::SignalLayout l;
    l.start_bit = static_cast<std::uint16_t>(s->start_bit);
    l.length = static_cast<std::uint8_t>(s->length);
    l.byte_order = s->byte_order == dbc::ByteOrder::kBigEndian ? hal::ByteOrder::kBigEndian
                                                               : hal::ByteOrder::kLittleEndian;
    l.is_signed = s->is_signed;
    // The DBC's reserved invalid raw value (GenSigInvalidValue, as sideslip-dbcgen reads it):
    // convert writes it for a value it had to clamp when the layout has no qualifier signal.
    bool has_invalid = false;
    std::int64_t invalid_raw = 0;
    const auto inv = s->attributes.find("GenSigInvalidValue");
    if (inv != s->attributes.end() && !inv->second.is_string &&
        inv->second.number == std::floor(inv->second.number) &&
        std::fabs(inv->second.number) < 9.2e18) {
      has_invalid = true;
      invalid_raw = static_cast<std::int64_t>(inv->second.number);
    }
    out.descriptor = hal::make_signal("", l, s->factor, s->offset, s->minimum, s->maximum,
                                      has_invalid, invalid_raw);
    return out;
  }

  // The raw value `key` of an integer signal (valid_value, sign_negative) must fit its field.
  std::int64_t raw_key_value(const toml::table& t, const std::string& table, const char* key,
                             std::int64_t fallback, const MappedSignal& s) const {
    const std::int64_t v = integer_key(t, table, key, fallback);
    const hal::SignalLayout& l = s.descriptor.layout;
    const bool fits =
        l.length >= 63U || (l.is_signed ? v >= -(std::int64_t{1} << (l.length - 1U)) &&
                                              v < (std::int64_t{1} << (l.length - 1U))
                                        : v >= 0 && v < (std::int64_t{1} << l.length));
    if (!fits) {
      const toml::node* n = t.get(key);
      fail(n != nullptr ? *n : static_cast<const toml::node&>(t),
           fmt::format("[{}]: {} = {} does not fit signal '{}' ({} bits, {})", table, key, v,
                       s.name, l.length, l.is_signed ? "signed" : "unsigned"));
    }
    return v;
  }

  std::string dbc_unit(const dbc::Message& m, const std::string& name) const {
    const dbc::Signal* s = m.find_signal(name);
    return s != nullptr ? s->unit : std::string();
  }

 private:
  const dbc::Message* by_id(std::uint32_t id) const {
    const dbc::Message* m = db_.find_message(id, false);
    return m != nullptr ? m : db_.find_message(id, true);
  }

  std::string map_;
  std::string dbc_;
  const dbc::Database& db_;
};

// True if two signals of one message have a bit in common (Intel or Motorola, up to 64 bytes).
bool share_bits(const MappedSignal& a, const MappedSignal& b) {
  std::array<std::uint8_t, 64> bits_a{};
  std::array<std::uint8_t, 64> bits_b{};
  (void)hal::codec_detail::insert_raw_chunked(bits_a.data(), bits_a.size(), a.descriptor.layout,
                                              ~std::uint64_t{0});
  (void)hal::codec_detail::insert_raw_chunked(bits_b.data(), bits_b.size(), b.descriptor.layout,
                                              ~std::uint64_t{0});
  for (std::size_t k = 0; k < bits_a.size(); ++k) {
    if ((bits_a[k] & bits_b[k]) != 0) return true;
  }
  return false;
}

InputBinding resolve(const Resolver& r, const toml::table& t, MappedInput input) {
  const InputSpec& spec = kInputs[static_cast<std::size_t>(input)];
  const std::string table = spec.table;
  std::set<std::string> allowed = {"message",     "signal",        "unit",         "invert",
                                   "sign_signal", "sign_negative", "valid_signal", "valid_value"};
  if (input == MappedInput::kSteeringAngle) allowed.insert("position");
  if (input == MappedInput::kSpeed) allowed.insert("signals");
  for (const auto& [k, node] : t) {
    if (allowed.count(std::string(k.str())) == 0) {
      r.fail(node, fmt::format("[{}]: unknown key '{}'", table, k.str()));
    }
  }
  InputBinding b;
  b.input = input;
  const dbc::Message& m = r.message(t, table);
  b.message_name = m.name;
  b.message_id = m.id;
  b.extended = m.extended;
  b.dlc = m.dlc;
  // The value signal(s): signal = "...", or for [speed] signals = [...] (their mean).
  const toml::node* one = t.get("signal");
  const toml::node* many = t.get("signals");
  if (one != nullptr && many != nullptr) {
    r.fail(*many, fmt::format("[{}]: give 'signal' or 'signals', not both", table));
  }
  const toml::node* unit_at = t.get("unit");
  std::string dbc_unit;
  if (many != nullptr) {
    const toml::array* a = many->as_array();
    if (a == nullptr || a->empty()) {
      r.fail(*many, fmt::format("[{}]: 'signals' must be a non-empty list of names", table));
    }
    for (const toml::node& e : *a) {
      if (!e.is_string()) r.fail(e, fmt::format("[{}]: 'signals' must hold names", table));
      const std::string name = *e.value<std::string>();
      b.values.push_back(r.signal(e, table, m, name));
      const std::string u = r.dbc_unit(m, name);
      if (unit_at == nullptr && b.values.size() > 1 && lower(u) != lower(dbc_unit)) {
        r.fail(e, fmt::format("[{}]: signals '{}' and '{}' have different DBC units; give 'unit'",
                              table, b.values.front().name, name));
      }
      if (b.values.size() == 1) dbc_unit = u;
    }
  } else {
    if (one == nullptr) r.fail(t, fmt::format("[{}]: missing key 'signal'", table));
    const std::string name = r.string_key(t, table, "signal", true);
    b.values.push_back(r.signal(*one, table, m, name));
    dbc_unit = r.dbc_unit(m, name);
  }
  // The unit: the map's, else the DBC's; it must be one of ours and fit the quantity.
  const std::string unit_name = r.string_key(t, table, "unit", false);
  const toml::node& unit_where = unit_at != nullptr ? *unit_at : (one != nullptr ? *one : *many);
  const std::string unit = unit_at != nullptr ? unit_name : dbc_unit;
  if (unit.empty()) {
    r.fail(unit_where, fmt::format("[{}]: signal '{}.{}' has no unit in the DBC; give 'unit'",
                                   table, m.name, b.values.front().name));
  }
  const Unit* u = find_unit(unit);
  if (u == nullptr) {
    r.fail(unit_where,
           fmt::format("[{}]: unknown unit '{}'{} (known: deg/s, rad/s, m/s^2, g, km/h, m/s, mph, "
                       "deg, rad)",
                       table, unit, unit_at != nullptr ? "" : " (from the DBC; give 'unit')"));
  }
  if (u->dimension != spec.dimension) {
    r.fail(unit_where, fmt::format("[{}]: unit '{}' does not fit: {} is {}", table, unit, table,
                                   dimension_name(spec.dimension)));
  }
  b.si_per_unit = u->si_per_unit;
  b.invert = r.bool_key(t, table, "invert");
  if (const toml::node* n = t.get("sign_signal")) {
    b.sign = r.signal(*n, table, m, r.string_key(t, table, "sign_signal", true));
    b.sign_negative = r.raw_key_value(t, table, "sign_negative", 1, *b.sign);
  } else if (const toml::node* sn = t.get("sign_negative")) {
    r.fail(*sn, fmt::format("[{}]: 'sign_negative' needs 'sign_signal'", table));
  }
  if (const toml::node* n = t.get("valid_signal")) {
    b.valid = r.signal(*n, table, m, r.string_key(t, table, "valid_signal", true));
    b.valid_value = r.raw_key_value(t, table, "valid_value", 0, *b.valid);
  } else if (const toml::node* vn = t.get("valid_value")) {
    r.fail(*vn, fmt::format("[{}]: 'valid_value' needs 'valid_signal'", table));
  }
  // The value, sign and qualifier signals must be distinct bits of the message: a DBC in which
  // they overlap (or a map naming one signal twice) decodes each from the other's bits.
  {
    std::vector<const MappedSignal*> used;
    for (const MappedSignal& v : b.values) used.push_back(&v);
    if (b.sign) used.push_back(&*b.sign);
    if (b.valid) used.push_back(&*b.valid);
    for (std::size_t i = 0; i < used.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (share_bits(*used[i], *used[j])) {
          r.fail(t, fmt::format("[{}]: signals '{}' and '{}' share bits of message '{}'", table,
                                used[j]->name, used[i]->name, m.name));
        }
      }
    }
  }
  // A factor of 0 (or not a number) carries no value: every frame would read as the offset.
  for (const MappedSignal& v : b.values) {
    const double factor = v.descriptor.factor;
    if (!(std::isfinite(factor) && factor != 0.0)) {
      r.fail(t, fmt::format("[{}]: signal '{}.{}' has factor {} in the DBC: it carries no value",
                            table, m.name, v.name, factor));
    }
  }
  if (input == MappedInput::kSteeringAngle) {
    const std::string pos = r.string_key(t, table, "position", true);
    if (pos == "hand_wheel") {
      b.position = SteeringPosition::kHandWheel;
    } else if (pos == "road_wheel") {
      b.position = SteeringPosition::kRoadWheel;
    } else {
      r.fail(*t.get("position"),
             fmt::format("[{}]: position '{}' must be hand_wheel or road_wheel", table, pos));
    }
  }
  if (b.values.size() > firmware::kCarMaxValueSignals) {
    r.fail(*many, fmt::format("[{}]: at most {} signals are averaged", table,
                              firmware::kCarMaxValueSignals));
  }
  firmware::CarInputBinding& c = b.car;
  c.message_id = b.message_id;
  c.extended = b.extended;
  c.dlc = static_cast<std::uint8_t>(b.dlc);
  for (const MappedSignal& v : b.values) c.values[c.value_count++] = v.descriptor;
  c.si_per_unit = b.si_per_unit;
  c.invert = b.invert;
  c.has_sign = b.sign.has_value();
  if (b.sign) c.sign = b.sign->descriptor;
  c.sign_negative = b.sign_negative;
  c.has_valid = b.valid.has_value();
  if (b.valid) c.valid = b.valid->descriptor;
  c.valid_value = b.valid_value;
  c.hand_wheel = b.position == SteeringPosition::kHandWheel;
  return b;
}

firmware::CarE2eProfile car_profile(E2eProfile p) {
  switch (p) {
    case E2eProfile::kNone:
      return firmware::CarE2eProfile::kNone;
    case E2eProfile::kCounter:
      return firmware::CarE2eProfile::kCounter;
    case E2eProfile::kAutosarP1:
      return firmware::CarE2eProfile::kAutosarP1;
    case E2eProfile::kAutosarP2:
      return firmware::CarE2eProfile::kAutosarP2;
    case E2eProfile::kAutosarP5:
      return firmware::CarE2eProfile::kAutosarP5;
  }
  return firmware::CarE2eProfile::kNone;
}

void fill_car_e2e(E2eBinding* e) {
  firmware::CarE2eBinding& c = e->car;
  c.message_id = e->message_id;
  c.extended = e->extended;
  c.dlc = static_cast<std::uint8_t>(e->dlc);
  c.profile = car_profile(e->profile);
  c.counter = e->counter.descriptor;
  if (e->crc) c.crc = e->crc->descriptor;
  c.data_id_list = e->data_id_list;
  c.data_id = e->data_id;
  c.crc_offset = static_cast<std::uint8_t>(e->crc_offset);
  c.p1_mode = e->p1_mode;
  if (e->p1_nibble) c.p1_nibble = e->p1_nibble->descriptor;
}

// One [e2e.MESSAGE] table: the profile, its counter/CRC signals (checked against the profile's
// fixed layout) and data IDs.
E2eBinding resolve_e2e(const Resolver& r, const std::string& label, const toml::table& t,
                       const InputMap& map) {
  const std::string table = "e2e." + label;
  const dbc::Message* m = r.lookup(label);
  if (m == nullptr) r.fail(t, fmt::format("[{}]: message '{}' is not in the DBC", table, label));
  E2eBinding e;
  e.message_name = m->name;
  e.message_id = m->id;
  e.extended = m->extended;
  e.dlc = m->dlc;
  bool mapped = false;
  for (const InputBinding& b : map.bindings) {
    mapped = mapped || (b.message_id == e.message_id && b.extended == e.extended);
  }
  if (!mapped) r.fail(t, fmt::format("[{}]: message '{}' carries no mapped input", table, m->name));
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    if (key != "profile" && key != "counter_signal" && key != "crc_signal" && key != "data_ids" &&
        key != "data_id_mode" && key != "data_id_nibble_signal") {
      r.fail(node, fmt::format("[{}]: unknown key '{}'", table, key));
    }
  }
  const std::string profile = r.string_key(t, table, "profile", true);
  const toml::node& at = *t.get("profile");
  if (profile == "none") return e;
  if (profile == "counter") {
    e.profile = E2eProfile::kCounter;
  } else if (profile == "autosar-p2") {
    e.profile = E2eProfile::kAutosarP2;
  } else if (profile == "autosar-p5") {
    e.profile = E2eProfile::kAutosarP5;
  } else if (profile == "autosar-p1") {
    e.profile = E2eProfile::kAutosarP1;
  } else {
    r.fail(at, fmt::format("[{}]: unknown profile '{}' (none, counter, autosar-p1, autosar-p2, "
                           "autosar-p5)",
                           table, profile));
  }
  if (e.profile != E2eProfile::kAutosarP1 &&
      (t.get("data_id_mode") != nullptr || t.get("data_id_nibble_signal") != nullptr)) {
    r.fail(t,
           fmt::format("[{}]: data_id_mode and data_id_nibble_signal belong to autosar-p1", table));
  }
  auto named_signal = [&](const char* key) {
    const std::string name = r.string_key(t, table, key, true);
    MappedSignal sig = r.signal(*t.get(key), table, *m, name);
    if (sig.descriptor.layout.is_signed) {
      r.fail(*t.get(key), fmt::format("[{}]: {} '{}' must be unsigned", table, key, name));
    }
    return sig;
  };
  e.counter = named_signal("counter_signal");
  const hal::SignalLayout& cl = e.counter.descriptor.layout;
  const bool little = cl.byte_order == hal::ByteOrder::kLittleEndian;
  // The car's counter is carried mod 16 into the ECU's 4-bit counters (transcode_to_bus_layout):
  // a narrower counter would wrap early there and read as a jump.
  if (cl.length < 4) {
    r.fail(*t.get("counter_signal"),
           fmt::format("[{}]: counter '{}' has {} bits; counters of fewer than 4 bits are not "
                       "supported",
                       table, e.counter.name, cl.length));
  }
  if (e.profile == E2eProfile::kCounter) {
    if (t.get("crc_signal") != nullptr || t.get("data_ids") != nullptr) {
      r.fail(t, fmt::format("[{}]: profile 'counter' takes counter_signal only", table));
    }
    fill_car_e2e(&e);
    return e;
  }
  e.crc = named_signal("crc_signal");
  const hal::SignalLayout& rl = e.crc->descriptor.layout;
  const toml::node* ids_node = t.get("data_ids");
  if (ids_node == nullptr) r.fail(t, fmt::format("[{}]: missing key 'data_ids'", table));
  const toml::array* ids = ids_node->as_array();
  std::vector<std::int64_t> values;
  if (ids != nullptr) {
    for (const toml::node& n : *ids) {
      if (!n.is_integer()) break;
      values.push_back(*n.value<std::int64_t>());
    }
  }
  const bool ids_ok = ids != nullptr && values.size() == ids->size();
  if (e.profile == E2eProfile::kAutosarP1) {
    // E2E_P01: an 8-bit CRC in one whole byte, a 4-bit counter on a nibble; one 16-bit data ID.
    const std::string mode = r.string_key(t, table, "data_id_mode", false);
    if (mode.empty() || mode == "both") {
      e.p1_mode = hal::E2eP01DataIdMode::kBoth;
    } else if (mode == "alt") {
      e.p1_mode = hal::E2eP01DataIdMode::kAlt;
    } else if (mode == "low") {
      e.p1_mode = hal::E2eP01DataIdMode::kLow;
    } else if (mode == "nibble") {
      e.p1_mode = hal::E2eP01DataIdMode::kNibble;
    } else {
      r.fail(*t.get("data_id_mode"),
             fmt::format("[{}]: data_id_mode '{}' must be both, alt, low or nibble", table, mode));
    }
    const bool crc_byte =
        rl.length == 8 && (rl.byte_order == hal::ByteOrder::kLittleEndian ? rl.start_bit % 8 == 0
                                                                          : rl.start_bit % 8 == 7);
    const bool counter_nibble =
        cl.length == 4 && (little ? cl.start_bit % 4 == 0 : cl.start_bit % 4 == 3);
    if (!crc_byte || !counter_nibble) {
      r.fail(at, fmt::format("[{}]: autosar-p1 needs an 8-bit CRC filling one byte and a 4-bit "
                             "counter on a nibble; '{}' and '{}' are not so",
                             table, e.crc->name, e.counter.name));
    }
    if (!ids_ok || values.size() != 1 || values[0] < 0 || values[0] > 0xFFFF) {
      r.fail(*ids_node,
             fmt::format("[{}]: autosar-p1 needs data_ids = [one integer 0..65535]", table));
    }
    e.crc_offset = rl.start_bit / 8U;
    e.data_id = static_cast<std::uint16_t>(values[0]);
    if (e.p1_mode == hal::E2eP01DataIdMode::kNibble) {
      if (t.get("data_id_nibble_signal") == nullptr) {
        r.fail(t, fmt::format("[{}]: data_id_mode 'nibble' needs data_id_nibble_signal", table));
      }
      e.p1_nibble = named_signal("data_id_nibble_signal");
      if (e.p1_nibble->descriptor.layout.length != 4) {
        r.fail(*t.get("data_id_nibble_signal"),
               fmt::format("[{}]: data_id_nibble_signal '{}' must have 4 bits", table,
                           e.p1_nibble->name));
      }
      if (e.data_id > 0x0FFF) {
        r.fail(*ids_node, fmt::format("[{}]: nibble mode carries data IDs up to 0x0FFF", table));
      }
    } else if (t.get("data_id_nibble_signal") != nullptr) {
      r.fail(*t.get("data_id_nibble_signal"),
             fmt::format("[{}]: data_id_nibble_signal needs data_id_mode = 'nibble'", table));
    }
  } else if (e.profile == E2eProfile::kAutosarP2) {
    // E2E_P02: CRC in byte 0, counter in the low nibble of byte 1; 16 data IDs of one byte.
    if (rl.byte_order != hal::ByteOrder::kLittleEndian || rl.start_bit != 0 || rl.length != 8 ||
        !little || cl.start_bit != 8 || cl.length != 4 || e.dlc < 2) {
      r.fail(at, fmt::format("[{}]: autosar-p2 needs the CRC in bits 0..7 and the counter in "
                             "bits 8..11 (Intel); '{}' and '{}' are not there",
                             table, e.crc->name, e.counter.name));
    }
    bool bytes = ids_ok && values.size() == 16;
    for (std::int64_t v : values) bytes = bytes && v >= 0 && v <= 0xFF;
    if (!bytes) {
      r.fail(*ids_node, fmt::format("[{}]: autosar-p2 needs data_ids = 16 integers 0..255 "
                                    "(DataIDList, one per counter value)",
                                    table));
    }
    for (std::size_t i = 0; i < 16; ++i) e.data_id_list[i] = static_cast<std::uint8_t>(values[i]);
  } else {
    // E2E_P05: 16-bit CRC little-endian at a byte offset, the 8-bit counter in the next byte.
    const bool crc_ok =
        rl.byte_order == hal::ByteOrder::kLittleEndian && rl.length == 16 && rl.start_bit % 8 == 0;
    const std::size_t off = rl.start_bit / 8U;
    if (!crc_ok || !little || cl.length != 8 || cl.start_bit != (off + 2U) * 8U ||
        e.dlc < off + 3U) {
      r.fail(at, fmt::format("[{}]: autosar-p5 needs a 16-bit Intel CRC on a byte boundary and "
                             "the 8-bit counter in the byte after it; '{}' and '{}' are not so",
                             table, e.crc->name, e.counter.name));
    }
    if (!ids_ok || values.size() != 1 || values[0] < 0 || values[0] > 0xFFFF) {
      r.fail(*ids_node,
             fmt::format("[{}]: autosar-p5 needs data_ids = [one integer 0..65535]", table));
    }
    e.crc_offset = off;
    e.data_id = static_cast<std::uint16_t>(values[0]);
  }
  fill_car_e2e(&e);
  return e;
}

// [output]: id = 0x... (and extended = true for a 29-bit ID) moves the estimate frame off
// dbc/sideslip.dbc's 0x3E0, e.g. where the car's bus already uses that ID. It must not be an ID
// the map reads.
void resolve_output(const Resolver& r, const toml::table& t, InputMap* map) {
  for (const auto& [k, node] : t) {
    if (k.str() != "id" && k.str() != "extended") {
      r.fail(node, fmt::format("[output]: unknown key '{}'", k.str()));
    }
  }
  const toml::node* id_node = t.get("id");
  if (id_node == nullptr) r.fail(t, "[output]: missing key 'id'");
  const bool extended = r.bool_key(t, "output", "extended");
  const std::int64_t id = r.integer_key(t, "output", "id", 0);
  const std::int64_t limit = extended ? 0x1FFFFFFF : 0x7FF;
  if (id < 0 || id > limit) {
    r.fail(*id_node, fmt::format("[output]: id {:#x} does not fit a {} ID", id,
                                 extended ? "29-bit" : "11-bit"));
  }
  for (const InputBinding& b : map->bindings) {
    if (b.message_id == static_cast<std::uint32_t>(id) && b.extended == extended) {
      r.fail(*id_node, fmt::format("[output]: id {:#x} is the mapped input message '{}'", id,
                                   b.message_name));
    }
  }
  map->output_id = static_cast<std::uint32_t>(id);
  map->output_extended = extended;
}

}  // namespace

InputMap load_input_map(const std::string& map_path, const std::string& dbc_path) {
  const dbc::ParseResult pr = dbc::parse_dbc_file(dbc_path);
  if (pr.error) throw InputError(dbc::format_error(dbc_path, *pr.error));
  std::ifstream in(map_path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}:0: cannot read the input map", map_path));
  std::ostringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), map_path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", map_path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  const Resolver r(map_path, dbc_path, *pr.database);
  for (const auto& [k, node] : root) {
    bool known = k.str() == "e2e" || k.str() == "output";
    for (const InputSpec& s : kInputs) known = known || k.str() == s.table;
    if (!known) r.fail(node, fmt::format("unknown table or key '{}'", k.str()));
    if (!node.is_table()) r.fail(node, fmt::format("'{}' must be a table", k.str()));
  }
  InputMap map;
  map.map_path = map_path;
  map.dbc_path = dbc_path;
  for (std::size_t i = 0; i < kMappedInputCount; ++i) {
    const toml::table* t = root[kInputs[i].table].as_table();
    if (t == nullptr) {
      throw InputError(
          fmt::format("{}:0: missing table [{}] (DBC {})", map_path, kInputs[i].table, dbc_path));
    }
    map.bindings[i] = resolve(r, *t, static_cast<MappedInput>(i));
    // Two inputs in one message: a value signal may share no bit with the other's signals (a
    // qualifier both inputs read, one status signal for yaw rate and a_y, is fine).
    const InputBinding& bi = map.bindings[i];
    for (std::size_t j = 0; j < i; ++j) {
      const InputBinding& bj = map.bindings[j];
      if (bj.message_id != bi.message_id || bj.extended != bi.extended) continue;
      const auto clash = [&](const InputBinding& x, const InputBinding& y) -> std::string {
        for (const MappedSignal& v : x.values) {
          for (const MappedSignal& w : y.values) {
            if (share_bits(v, w)) return v.name + "' and '" + w.name;
          }
          if (y.sign && share_bits(v, *y.sign)) return v.name + "' and '" + y.sign->name;
          if (y.valid && share_bits(v, *y.valid)) return v.name + "' and '" + y.valid->name;
        }
        return {};
      };
      std::string pair = clash(bi, bj);
      if (pair.empty()) pair = clash(bj, bi);
      if (!pair.empty()) {
        r.fail(*t, fmt::format("[{}]: signals '{}' share bits of message '{}' with [{}]",
                               kInputs[i].table, pair, bi.message_name, kInputs[j].table));
      }
    }
  }
  if (const toml::table* e2e = root["e2e"].as_table()) {
    for (const auto& [k, node] : *e2e) {
      if (!node.is_table()) r.fail(node, fmt::format("[e2e]: '{}' must be a table", k.str()));
      E2eBinding b = resolve_e2e(r, std::string(k.str()), *node.as_table(), map);
      if (map.protection(b.message_id, b.extended) != nullptr) {
        r.fail(node,
               fmt::format("[e2e.{}]: message '{}' is protected twice", k.str(), b.message_name));
      }
      if (b.profile != E2eProfile::kNone) map.e2e.push_back(b);
    }
  }
  if (map.e2e.size() > firmware::kCarMaxE2eMessages) {
    throw InputError(fmt::format("{}:0: at most {} messages can be protected (DBC {})", map_path,
                                 firmware::kCarMaxE2eMessages, dbc_path));
  }
  if (const toml::table* out = root["output"].as_table()) resolve_output(r, *out, &map);
  // The default 0x3E0 too: the estimate must not go out with the ID of a mapped input message.
  for (const InputBinding& b : map.bindings) {
    if (b.message_id == map.output_id && b.extended == map.output_extended) {
      throw InputError(
          fmt::format("{}:0: the estimate's ID {:#x} is the mapped input message "
                      "'{}' (DBC {}); move it with [output] id = ...",
                      map_path, map.output_id, b.message_name, dbc_path));
    }
  }
  for (std::size_t i = 0; i < kMappedInputCount; ++i) map.layout.inputs[i] = map.bindings[i].car;
  for (const E2eBinding& e : map.e2e) map.layout.e2e[map.layout.e2e_count++] = e.car;
  map.layout.output_id = map.output_id;
  map.layout.output_extended = map.output_extended;
  return map;
}

bool decode_physical(const MappedSignal& s, const hal::CanFrame& frame, double* value) {
  const hal::SignalStatus st =
      hal::decode_signal(s.descriptor, frame.data, static_cast<std::size_t>(frame.len), value);
  return st == hal::SignalStatus::kOk;
}

bool decode_input(const InputBinding& b, const hal::CanFrame& frame, double steering_ratio,
                  double* si) {
  return firmware::car_decode_input(b.car, b.input, frame, steering_ratio, si);
}

E2eFrameCheck check_e2e(const E2eBinding& e, const hal::CanFrame& frame, std::uint32_t* counter) {
  return firmware::car_check_e2e(e.car, frame, counter);
}

void protect_e2e(const E2eBinding& e, std::uint32_t counter, hal::CanFrame* frame) {
  firmware::car_protect_e2e(e.car, counter, frame);
}

std::vector<canlog::LogFrame> transcode_to_bus_layout(const InputMap& map,
                                                      const std::vector<canlog::LogFrame>& frames,
                                                      const VehicleFile& v) {
  firmware::CarBusTranscoder transcoder(&map.layout, v.estimator.vehicle.steering_ratio,
                                        v.estimator.sample_period_s);
  std::vector<canlog::LogFrame> out;
  out.reserve(frames.size() * 2);
  hal::CanFrame written[firmware::kCarInputCount];
  for (const canlog::LogFrame& lf : frames) {
    const std::size_t n = transcoder.transcode(lf.timed.frame, written);
    for (std::size_t i = 0; i < n; ++i) {
      canlog::LogFrame o;
      o.interface_name = lf.interface_name;
      o.timed.timestamp_us = lf.timed.timestamp_us;
      o.timed.frame = written[i];
      out.push_back(o);
    }
  }
  return out;
}

EcuRunResult run_ecu_on_car_bus(const InputMap& map, const std::vector<canlog::LogFrame>& frames,
                                const VehicleFile& v, const EcuRunOptions& o,
                                std::size_t transmit_lag) {
  EcuRunResult r = run_ecu_offline(v, transcode_to_bus_layout(map, frames, v), o, transmit_lag);
  for (canlog::LogFrame& f : r.output_frames) {
    f.timed.frame.id = map.layout.output_id;
    f.timed.frame.extended = map.layout.output_extended;
  }
  return r;
}

namespace {

// Order of the inputs inside one car frame: the yaw rate last.
constexpr const auto& kFrameOrder = firmware::kCarFrameOrder;

// The dataset's value of one input in SI (road-wheel angle for steering).
double dataset_value(const Dataset& d, MappedInput input, std::size_t k) {
  switch (input) {
    case MappedInput::kYawRate:
      return d.yaw_rate_radps[k];
    case MappedInput::kLateralAccel:
      return d.lateral_accel_mps2[k];
    case MappedInput::kSteeringAngle:
      return d.steering_angle_rad[k];
    case MappedInput::kSpeed:
      return d.speed_mps[k];
  }
  return 0.0;
}

std::int64_t phase_us(const ConvertOptions& o, MappedInput input) {
  switch (input) {
    case MappedInput::kYawRate:
      return o.yaw_rate_phase_us;
    case MappedInput::kLateralAccel:
      return o.lateral_accel_phase_us;
    case MappedInput::kSteeringAngle:
      return o.steering_phase_us;
    case MappedInput::kSpeed:
      return o.speed_phase_us;
  }
  return 0;
}

// A raw value of the binding's qualifier other than valid_value: the qualifier's own invalid
// value when its DBC reserves one, else 1 (0 when valid_value is not 0; -1 for a signed 1-bit
// field, which holds only 0 and -1).
std::int64_t not_valid_raw(const InputBinding& b) {
  const hal::SignalDescriptor& q = b.valid->descriptor;
  if (q.has_invalid && q.invalid_raw != b.valid_value) return q.invalid_raw;
  if (b.valid_value != 0) return 0;
  return q.layout.is_signed && q.layout.length == 1U ? -1 : 1;
}

// Writes one binding's value (SI) into the frame; counts clamped fields. A value the layout
// cannot carry is clamped and, as the car's ESC would send it, marked unusable: the binding's
// qualifier (valid_signal) gets a value other than valid_value; without a qualifier, each clamped
// value signal gets the DBC's invalid value (GenSigInvalidValue) if it has one. Returns kFlagged
// when the sample was so marked, kClamped when it was clamped with no way to mark it.
enum class Encoded : std::uint8_t { kInRange, kFlagged, kClamped };

Encoded encode_input(const InputBinding& b, double si, double ratio, hal::CanFrame* f,
                     std::size_t* saturated, std::size_t row) {
  double value = si;
  if (b.input == MappedInput::kSteeringAngle && b.position == SteeringPosition::kHandWheel) {
    value *= ratio;
  }
  value /= b.si_per_unit;
  if (b.invert) value = -value;
  const std::size_t len = static_cast<std::size_t>(f->len);
  auto count = [&](hal::SignalStatus st, const std::string& name) {
    if (st == hal::SignalStatus::kSaturated) ++*saturated;
    if (st != hal::SignalStatus::kOk && st != hal::SignalStatus::kSaturated) {
      throw InputError(fmt::format("row {}: {}.{} could not be encoded (non-finite value)", row + 1,
                                   b.message_name, name));
    }
    return st == hal::SignalStatus::kSaturated;
  };
  if (b.sign) {
    const bool negative = value < 0.0;
    value = std::fabs(value);
    const std::int64_t positive = b.sign_negative == 0 ? 1 : 0;
    count(hal::encode_integer(b.sign->descriptor, negative ? b.sign_negative : positive,
                              hal::SignalStatus::kOk, f->data, len),
          b.sign->name);
  }
  bool clamped = false;
  bool marked_invalid = false;
  for (const MappedSignal& s : b.values) {
    if (!count(hal::encode_signal(s.descriptor, value, hal::SignalStatus::kOk, f->data, len),
               s.name)) {
      continue;
    }
    clamped = true;
    if (!b.valid && s.descriptor.has_invalid) {
      count(hal::encode_signal(s.descriptor, 0.0, hal::SignalStatus::kInvalid, f->data, len),
            s.name);
      marked_invalid = true;
    }
  }
  if (b.valid) {
    // The qualifier's invalid value needs the kInvalid request (kOk would step off it).
    const hal::SignalStatus st =
        !clamped ? hal::encode_integer(b.valid->descriptor, b.valid_value, hal::SignalStatus::kOk,
                                       f->data, len)
        : b.valid->descriptor.has_invalid && not_valid_raw(b) == b.valid->descriptor.invalid_raw
            ? hal::encode_integer(b.valid->descriptor, std::int64_t{0}, hal::SignalStatus::kInvalid,
                                  f->data, len)
            : hal::encode_integer(b.valid->descriptor, not_valid_raw(b), hal::SignalStatus::kOk,
                                  f->data, len);
    count(st, b.valid->name);
    marked_invalid = clamped;
  }
  if (!clamped) return Encoded::kInRange;
  return marked_invalid ? Encoded::kFlagged : Encoded::kClamped;
}

}  // namespace

MappedConvertResult convert_to_mapped_frames(const Dataset& d, const VehicleFile& v,
                                             const InputMap& map, const ConvertOptions& o) {
  // The mapped messages, each with the inputs it carries (in kFrameOrder) and its phase: that of
  // its latest input, so a message carrying the yaw rate comes last in the cycle.
  struct Group {
    const InputBinding* first;
    std::vector<MappedInput> inputs;
    std::int64_t phase_us;
  };
  std::vector<Group> groups;
  for (MappedInput input : kFrameOrder) {
    const InputBinding& b = map.binding(input);
    auto same = [&](const Group& g) {
      return g.first->message_id == b.message_id && g.first->extended == b.extended;
    };
    auto it = std::find_if(groups.begin(), groups.end(), same);
    if (it == groups.end()) {
      groups.push_back(Group{&b, {input}, phase_us(o, input)});
    } else {
      it->inputs.push_back(input);
      it->phase_us = std::max(it->phase_us, phase_us(o, input));
    }
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.phase_us < b.phase_us; });
  const double ratio = v.estimator.vehicle.steering_ratio;
  MappedConvertResult res;
  res.frames.reserve(d.size() * groups.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    const std::int64_t t0 = static_cast<std::int64_t>(std::llround(d.t_s[k] * 1e6));
    for (const Group& g : groups) {
      canlog::LogFrame lf;
      lf.interface_name = o.interface_name;
      lf.timed.timestamp_us = t0 + g.phase_us;
      hal::CanFrame& f = lf.timed.frame;
      f.id = g.first->message_id;
      f.extended = g.first->extended;
      f.len = static_cast<std::uint8_t>(g.first->dlc);
      f.fd = g.first->dlc > 8;
      for (MappedInput input : g.inputs) {
        const Encoded e = encode_input(map.binding(input), dataset_value(d, input, k), ratio, &f,
                                       &res.saturated_values, k);
        const auto i = static_cast<std::size_t>(input);
        if (e == Encoded::kFlagged) ++res.flagged_samples[i];
        if (e == Encoded::kClamped) ++res.clamped_unflagged_samples[i];
      }
      if (const E2eBinding* e2e = map.protection(f.id, f.extended)) {
        protect_e2e(*e2e, static_cast<std::uint32_t>(k), &f);
      }
      res.frames.push_back(lf);
    }
  }
  return res;
}

}  // namespace sideslip::host
