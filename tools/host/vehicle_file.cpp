#include "host/vehicle_file.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

namespace sideslip::host {

namespace {

struct Key {
  const char* name;
  double* dest;
  bool required;
};

std::string where(const std::string& label, const toml::source_region& src) {
  return fmt::format("{}:{}", label, src.begin.line);
}

// Reads the keys of one table; rejects unknown keys and wrong types.
void read_table(const toml::table& table, const std::string& section, const std::string& label,
                const std::vector<Key>& keys,
                const std::map<std::string, std::string*>& strings = {}) {
  for (const auto& [k, node] : table) {
    const std::string key(k.str());
    bool known = strings.count(key) != 0;
    for (const Key& spec : keys) known = known || key == spec.name;
    if (!known) {
      throw InputError(fmt::format("{}: unknown key '{}{}'", where(label, node.source()),
                                   section.empty() ? "" : section + ".", key));
    }
  }
  for (const auto& [name, dest] : strings) {
    const toml::node* node = table.get(name);
    if (node == nullptr) continue;
    if (!node->is_string()) {
      throw InputError(fmt::format("{}: key '{}{}' must be a string", where(label, node->source()),
                                   section.empty() ? "" : section + ".", name));
    }
    *dest = node->value<std::string>().value_or("");
  }
  for (const Key& spec : keys) {
    const toml::node* node = table.get(spec.name);
    const std::string full = (section.empty() ? "" : section + ".") + spec.name;
    if (node == nullptr) {
      if (spec.required) {
        throw InputError(
            fmt::format("{}:{}: missing key '{}'", label, table.source().begin.line, full));
      }
      continue;
    }
    if (!node->is_number()) {
      throw InputError(
          fmt::format("{}: key '{}' must be a number", where(label, node->source()), full));
    }
    // An integer past 2^53 has no exact double: toml++ gives none, and 0 was used (a seed of
    // 2^54 ran seed 0's drive).
    const std::optional<double> value = node->value<double>();
    if (!value) {
      throw InputError(
          fmt::format("{}: key '{}' is an integer too large to read exactly (at "
                      "most 2^53 = 9007199254740992)",
                      where(label, node->source()), full));
    }
    *spec.dest = *value;
  }
}

const toml::table* sub_table(const toml::table& root, const char* name, const std::string& label,
                             bool required) {
  const toml::node* node = root.get(name);
  if (node == nullptr) {
    if (required) throw InputError(fmt::format("{}:1: missing table [{}]", label, name));
    return nullptr;
  }
  if (!node->is_table()) {
    throw InputError(fmt::format("{}: '{}' must be a table", where(label, node->source()), name));
  }
  return node->as_table();
}

bool finite_in(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

// A range check of key ("table.key"), naming the key's line when the file holds it (the table's
// defaults have none).
void require(bool ok, const toml::table& root, const std::string& label, const std::string& key,
             const char* reason) {
  if (ok) return;
  const toml::node* n = root.at_path(key).node();
  throw InputError(fmt::format("{}: key '{}' {}", n != nullptr ? where(label, n->source()) : label,
                               key, reason));
}

struct SensorKeyNames {
  std::string noise, bias, quantum, delay, cycle;
};

SensorKeyNames sensor_keys(const char* signal, const char* unit) {
  return {fmt::format("{}_noise_{}", signal, unit), fmt::format("{}_bias_{}", signal, unit),
          fmt::format("{}_quantum_{}", signal, unit), fmt::format("{}_delay_s", signal),
          fmt::format("{}_cycle_s", signal)};
}

struct SensorSpec {
  const char* signal;
  const char* unit;
  SensorChannel* channel;
};

std::vector<SensorSpec> sensor_specs(SensorSettings* s) {
  return {{"speed", "mps", &s->speed},
          {"lateral_accel", "mps2", &s->lateral_accel},
          {"yaw_rate", "radps", &s->yaw_rate},
          {"steering", "rad", &s->steering}};
}

// [tyre], [simulation], [sensors]: used by `sideslip simulate` only.
void read_simulator_tables(const toml::table& root, const std::string& label, VehicleFile* v) {
  if (const toml::table* t = sub_table(root, "tyre", label, false)) {
    v->has_tyre = true;
    TyreModel& ty = v->tyre;
    read_table(*t, "tyre", label,
               {{"front_b", &ty.front.b, true},
                {"front_c", &ty.front.c, true},
                {"front_e", &ty.front.e, true},
                {"front_mu", &ty.front.mu, true},
                {"rear_b", &ty.rear.b, true},
                {"rear_c", &ty.rear.c, true},
                {"rear_e", &ty.rear.e, true},
                {"rear_mu", &ty.rear.mu, true}});
    const struct {
      const char* axle;
      const TyreAxle* a;
    } axles[] = {{"front", &ty.front}, {"rear", &ty.rear}};
    for (const auto& ax : axles) {
      const std::string p = fmt::format("tyre.{}_", ax.axle);
      require(finite_in(ax.a->b, 0.1, 100.0), root, label, p + "b", "must be in [0.1, 100] 1/rad");
      require(finite_in(ax.a->c, 0.5, 3.0), root, label, p + "c", "must be in [0.5, 3]");
      require(finite_in(ax.a->e, -10.0, 1.0), root, label, p + "e", "must be in [-10, 1]");
      require(finite_in(ax.a->mu, 0.05, 3.0), root, label, p + "mu", "must be in [0.05, 3]");
    }
  }
  if (const toml::table* t = sub_table(root, "simulation", label, false)) {
    v->has_simulation = true;
    SimulationSettings& s = v->simulation;
    read_table(*t, "simulation", label,
               {{"cog_height_m", &s.cog_height_m, false},
                {"roll_gradient_radpmps2", &s.roll_gradient_radpmps2, false},
                {"integration_step_s", &s.integration_step_s, false},
                {"steering_rate_limit_radps", &s.steering_rate_limit_radps, false},
                {"seed", &s.seed, false}});
    require(finite_in(s.cog_height_m, 0.0, 3.0), root, label, "simulation.cog_height_m",
            "must be in [0, 3] m");
    require(finite_in(s.roll_gradient_radpmps2, 0.0, 0.05), root, label,
            "simulation.roll_gradient_radpmps2", "must be in [0, 0.05] rad/(m/s^2)");
    const double ratio = v->estimator.sample_period_s / s.integration_step_s;
    require(
        finite_in(s.integration_step_s, 1e-5, 0.01) && std::fabs(ratio - std::round(ratio)) < 1e-9,
        root, label, "simulation.integration_step_s",
        "must be in [1e-5, 0.01] s and divide sample_period_s");
    require(finite_in(s.steering_rate_limit_radps, 0.01, 100.0), root, label,
            "simulation.steering_rate_limit_radps", "must be in [0.01, 100] rad/s");
    require(finite_in(s.seed, 0.0, 9007199254740992.0) && s.seed == std::floor(s.seed), root, label,
            "simulation.seed", "must be an integer in [0, 2^53]");
  }
  if (const toml::table* t = sub_table(root, "sensors", label, false)) {
    v->has_sensors = true;
    std::vector<SensorKeyNames> names;
    std::vector<Key> keys;
    const auto specs = sensor_specs(&v->sensors);
    names.reserve(specs.size());
    for (const SensorSpec& sp : specs) names.push_back(sensor_keys(sp.signal, sp.unit));
    for (std::size_t i = 0; i < specs.size(); ++i) {
      SensorChannel* c = specs[i].channel;
      keys.push_back({names[i].noise.c_str(), &c->noise, false});
      keys.push_back({names[i].bias.c_str(), &c->bias, false});
      keys.push_back({names[i].quantum.c_str(), &c->quantum, false});
      keys.push_back({names[i].delay.c_str(), &c->delay_s, false});
      keys.push_back({names[i].cycle.c_str(), &c->cycle_s, false});
    }
    read_table(*t, "sensors", label, keys);
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const SensorChannel* c = specs[i].channel;
      const std::string p = "sensors.";
      require(finite_in(c->noise, 0.0, 1e3), root, label, p + names[i].noise,
              "must be in [0, 1e3]");
      require(finite_in(c->bias, -1e3, 1e3), root, label, p + names[i].bias,
              "must be in [-1e3, 1e3]");
      require(finite_in(c->quantum, 0.0, 1e3), root, label, p + names[i].quantum,
              "must be in [0, 1e3]");
      require(finite_in(c->delay_s, 0.0, 1.0), root, label, p + names[i].delay,
              "must be in [0, 1] s");
      require(finite_in(c->cycle_s, 1e-4, 1.0), root, label, p + names[i].cycle,
              "must be in [1e-4, 1] s");
    }
  }
}

// [ay_offset]: the 3-state smoother's settings. Errors name FILE:LINE and the key.
void read_ay_offset_table(const toml::table& root, const std::string& label, VehicleFile* v) {
  const toml::table* t = sub_table(root, "ay_offset", label, false);
  if (t == nullptr) return;
  v->has_ay_offset = true;
  core::OffsetNoise<double>& o = v->ay_offset;
  read_table(*t, "ay_offset", label,
             {{"offset_walk_mps2", &o.offset_walk_mps2, false},
              {"offset_initial_mps2", &o.offset_initial_mps2, false}});
  const auto check = [&](bool ok, const char* key, const char* reason) {
    if (ok) return;
    const toml::node* node = t->get(key);
    throw InputError(fmt::format("{}: key 'ay_offset.{}' {}",
                                 node != nullptr
                                     ? where(label, node->source())
                                     : fmt::format("{}:{}", label, t->source().begin.line),
                                 key, reason));
  };
  check(finite_in(o.offset_walk_mps2, 1e-9, 10.0), "offset_walk_mps2", "must be in [1e-9, 10]");
  check(finite_in(o.offset_initial_mps2, 1e-6, 100.0), "offset_initial_mps2",
        "must be in [1e-6, 100]");
}

// A core validate() refusal of a table's values as FILE:LINE: key 'TABLE.FIELD' REASON (the line
// of the key, or of the table when the file leaves the key at its default).
void throw_if_refused(const core::ParamCheck& c, const toml::table& t, const char* table,
                      const std::string& label) {
  if (c.ok()) return;
  const toml::node* node = t.get(c.bad_field);
  throw InputError(fmt::format("{}: key '{}.{}' {}",
                               node != nullptr ? where(label, node->source())
                                               : fmt::format("{}:{}", label, t.source().begin.line),
                               table, c.bad_field, c.reason));
}

// [monitor]: the model band this file's parameters deserve. Errors name FILE:LINE and the key.
void read_monitor_table(const toml::table& root, const std::string& label, VehicleFile* v) {
  const toml::table* t = sub_table(root, "monitor", label, false);
  if (t == nullptr) return;
  v->has_model_band = true;
  ModelBand& b = v->model_band;
  double road_mu = std::nan("");
  read_table(*t, "monitor", label,
             {{"model_sigma_base_rad", &b.base_rad, false},
              {"model_sigma_rear_slip_fraction", &b.rear_slip_fraction, false},
              {"road_mu", &road_mu, false}});
  core::ConsistencyMonitorConfig<double> mc;
  mc.model_sigma_base_rad = b.base_rad;
  mc.model_sigma_rear_slip_fraction = b.rear_slip_fraction;
  throw_if_refused(core::validate(mc), *t, "monitor", label);
  if (t->get("road_mu") != nullptr) {
    // The believed road friction arms the monitor's friction gate (the core's range without its
    // 0, off: a file that states no friction leaves the key out).
    if (!finite_in(road_mu, 0.05, 3.0)) {
      throw_if_refused(core::ParamCheck{"road_mu", "must be in [0.05, 3]"}, *t, "monitor", label);
    }
    v->road_mu = road_mu;
  }
}

// [blend]: the Kalman filter's weight in the blend and how it follows the two models' sigma.
// Errors name FILE:LINE and the key.
void read_blend_table(const toml::table& root, const std::string& label, VehicleFile* v) {
  const toml::table* t = sub_table(root, "blend", label, false);
  if (t == nullptr) return;
  v->has_blend = true;
  double sigma_power = v->blend_sigma_power;
  read_table(
      *t, "blend", label,
      {{"linear_weight", &v->blend_linear_weight, false}, {"sigma_power", &sigma_power, false}});
  if (!(sigma_power == std::floor(sigma_power) && sigma_power >= 0.0 && sigma_power <= 3.0)) {
    throw_if_refused(core::ParamCheck{"sigma_power", "must be 0, 1, 2 or 3"}, *t, "blend", label);
  }
  v->blend_sigma_power = static_cast<int>(sigma_power);
  core::BlendConfig<double> bc;
  bc.linear_weight = v->blend_linear_weight;
  bc.sigma_power = v->blend_sigma_power;
  throw_if_refused(core::validate(bc), *t, "blend", label);
}

// [nonlinear]: the saturating-tyre smoother's settings and factor noise (its noise starts from
// [factor_noise], so read after it). Errors name FILE:LINE and the key.
void read_nonlinear_table(const toml::table& root, const std::string& label, VehicleFile* v) {
  NonlinearSettings& n = v->nonlinear;
  n.noise = v->estimator.noise;
  const toml::table* t = sub_table(root, "nonlinear", label, false);
  if (t == nullptr) return;
  v->has_nonlinear = true;
  double tyre_mu = std::nan("");
  read_table(*t, "nonlinear", label,
             {{"tyre_mu", &tyre_mu, false},
              {"gauss_newton_iterations", &n.gauss_newton_iterations, false},
              {"lateral_accel_gain", &n.lateral_accel_gain, false},
              {"force_error_fraction", &n.force_error_fraction, false},
              {"force_error_quadratic", &n.force_error_quadratic, false},
              {"stiffness_walk", &n.stiffness_walk, false},
              {"stiffness_initial", &n.stiffness_initial, false},
              {"beta_dynamics_rad", &n.noise.beta_dynamics_rad, false},
              {"yaw_rate_dynamics_radps", &n.noise.yaw_rate_dynamics_radps, false},
              {"yaw_rate_meas_radps", &n.noise.yaw_rate_meas_radps, false},
              {"lateral_accel_mps2", &n.noise.lateral_accel_mps2, false},
              {"initial_prior", &n.noise.initial_prior, false},
              {"window_prior", &n.noise.window_prior, false}});
  const auto at = [&](const char* key) {
    const toml::node* node = t->get(key);
    return node != nullptr ? where(label, node->source())
                           : fmt::format("{}:{}", label, t->source().begin.line);
  };
  const auto check = [&](bool ok, const char* key, const char* reason) {
    if (!ok) throw InputError(fmt::format("{}: key 'nonlinear.{}' {}", at(key), key, reason));
  };
  if (t->get("tyre_mu") != nullptr) {
    check(finite_in(tyre_mu, 0.05, 1e12), "tyre_mu", "must be in [0.05, 1e12]");
    n.tyre_mu = tyre_mu;
  }
  check(finite_in(n.gauss_newton_iterations, 1.0, 8.0) &&
            n.gauss_newton_iterations == std::floor(n.gauss_newton_iterations),
        "gauss_newton_iterations", "must be an integer in [1, 8]");
  check(finite_in(n.lateral_accel_gain, 0.5, 2.0), "lateral_accel_gain", "must be in [0.5, 2]");
  check(finite_in(n.force_error_fraction, 0.0, 1.0), "force_error_fraction", "must be in [0, 1]");
  check(finite_in(n.force_error_quadratic, 0.0, 1.0), "force_error_quadratic", "must be in [0, 1]");
  check(finite_in(n.stiffness_walk, 1e-9, 1.0), "stiffness_walk", "must be in [1e-9, 1]");
  check(finite_in(n.stiffness_initial, 1e-6, 10.0), "stiffness_initial", "must be in [1e-6, 10]");
  const core::ParamCheck c = core::validate(n.noise);
  if (!c.ok()) {
    throw InputError(
        fmt::format("{}: key 'nonlinear.{}' {}", at(c.bad_field), c.bad_field, c.reason));
  }
}

}  // namespace

VehicleFile parse_vehicle_toml(const std::string& text, const std::string& file_label) {
  toml::table root;
  try {
    root = toml::parse(text, file_label);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", file_label, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  VehicleFile v;
  auto& est = v.estimator;
  // Top level: only these keys and tables.
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (key != "name" && key != "sample_period_s" && key != "vehicle" && key != "factor_noise" &&
        key != "limits" && key != "kalman" && key != "tyre" && key != "simulation" &&
        key != "sensors" && key != "nonlinear" && key != "ay_offset" && key != "monitor" &&
        key != "blend") {
      throw InputError(fmt::format("{}: unknown key '{}'", where(file_label, node.source()), key));
    }
  }
  if (const toml::node* n = root.get("name")) {
    if (!n->is_string()) {
      throw InputError(
          fmt::format("{}: key 'name' must be a string", where(file_label, n->source())));
    }
    v.name = n->value<std::string>().value_or("");
  }
  if (const toml::node* n = root.get("sample_period_s")) {
    if (!n->is_number()) {
      throw InputError(fmt::format("{}: key 'sample_period_s' must be a number",
                                   where(file_label, n->source())));
    }
    est.sample_period_s = n->value<double>().value_or(0.0);
    // Checked here, before [simulation] divides it (a NaN blamed integration_step_s). From
    // 1 ms: the ECU's cycle is whole microseconds, and 1e-9 s became a cycle of 0, rejected as
    // if --lag were wrong.
    if (!(std::isfinite(est.sample_period_s) && est.sample_period_s >= 1e-3 &&
          est.sample_period_s <= 1.0)) {
      throw InputError(fmt::format("{}: key 'sample_period_s' must be in [0.001, 1] s",
                                   where(file_label, n->source())));
    }
  }
  const toml::table* veh = sub_table(root, "vehicle", file_label, true);
  read_table(*veh, "vehicle", file_label,
             {{"mass_kg", &est.vehicle.mass_kg, true},
              {"yaw_inertia_kgm2", &est.vehicle.yaw_inertia_kgm2, true},
              {"cog_to_front_axle_m", &est.vehicle.cog_to_front_axle_m, true},
              {"cog_to_rear_axle_m", &est.vehicle.cog_to_rear_axle_m, true},
              {"cornering_stiffness_front_npr", &est.vehicle.cornering_stiffness_front_npr, true},
              {"cornering_stiffness_rear_npr", &est.vehicle.cornering_stiffness_rear_npr, true},
              {"steering_ratio", &est.vehicle.steering_ratio, true}});
  if (const toml::table* t = sub_table(root, "factor_noise", file_label, false)) {
    read_table(*t, "factor_noise", file_label,
               {{"beta_dynamics_rad", &est.noise.beta_dynamics_rad, false},
                {"yaw_rate_dynamics_radps", &est.noise.yaw_rate_dynamics_radps, false},
                {"yaw_rate_meas_radps", &est.noise.yaw_rate_meas_radps, false},
                {"lateral_accel_mps2", &est.noise.lateral_accel_mps2, false},
                {"initial_prior", &est.noise.initial_prior, false},
                {"window_prior", &est.noise.window_prior, false}});
  }
  if (const toml::table* t = sub_table(root, "limits", file_label, false)) {
    read_table(*t, "limits", file_label,
               {{"min_speed_mps", &est.limits.min_speed_mps, false},
                {"max_speed_mps", &est.limits.max_speed_mps, false},
                {"max_steering_angle_rad", &est.limits.max_steering_angle_rad, false},
                {"max_lateral_accel_mps2", &est.limits.max_lateral_accel_mps2, false},
                {"max_yaw_rate_radps", &est.limits.max_yaw_rate_radps, false}});
  }
  if (const toml::table* t = sub_table(root, "kalman", file_label, false)) {
    std::string mode = "steering";
    read_table(*t, "kalman", file_label,
               {{"steering_noise_rad", &v.kalman.steering_noise_rad, false},
                {"beta_process_rad", &v.kalman.beta_process_rad, false},
                {"yaw_rate_process_radps", &v.kalman.yaw_rate_process_radps, false},
                {"lateral_accel_meas_mps2", &v.kalman.lateral_accel_meas_mps2, false},
                {"yaw_rate_meas_radps", &v.kalman.yaw_rate_meas_radps, false},
                {"initial_sigma", &v.kalman.initial_sigma, false}},
               {{"process_noise", &mode}});
    if (mode == "steering") {
      v.kalman.process_noise = core::ProcessNoiseModel::kSteering;
    } else if (mode == "diagonal") {
      v.kalman.process_noise = core::ProcessNoiseModel::kDiagonal;
    } else {
      throw InputError(
          fmt::format("{}: key 'kalman.process_noise' must be \"steering\" or "
                      "\"diagonal\", got \"{}\"",
                      where(file_label, t->get("process_noise")->source()), mode));
    }
  }
  read_simulator_tables(root, file_label, &v);
  read_nonlinear_table(root, file_label, &v);
  read_ay_offset_table(root, file_label, &v);
  read_monitor_table(root, file_label, &v);
  read_blend_table(root, file_label, &v);
  // Physical plausibility: name the offending key and its line (the table's when the key is
  // left at its default; a default that fails is only possible through another table's value).
  const auto refuse = [&](const core::ParamCheck& c, const char* table) {
    if (c.ok()) return;
    const toml::table* t = root.get_as<toml::table>(table);
    if (t != nullptr) throw_if_refused(c, *t, table, file_label);
    throw InputError(fmt::format("{}: key '{}.{}' {}", file_label, table, c.bad_field, c.reason));
  };
  refuse(core::validate(est.vehicle), "vehicle");
  refuse(core::validate(est.noise), "factor_noise");
  refuse(core::validate(est.limits), "limits");
  const core::ParamCheck all = core::validate(est);
  if (!all.ok()) {
    const toml::node* n = root.get(all.bad_field);
    throw InputError(fmt::format("{}: key '{}' {}",
                                 n != nullptr ? where(file_label, n->source()) : file_label,
                                 all.bad_field, all.reason));
  }
  refuse(core::validate(v.kalman), "kalman");
  return v;
}

VehicleFile load_vehicle_file(const std::filesystem::path& file) {
  if (std::filesystem::is_directory(file)) {
    throw InputError(fmt::format("{}:0: is a folder, not a vehicle file", file.string()));
  }
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}:0: cannot open vehicle file", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_vehicle_toml(ss.str(), file.string());
}

namespace {
// A TOML basic string: a name with a quote, a backslash or a newline (all legal in a vehicle
// file's name) was written bare, and the calibrated file did not parse.
std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7F) {
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
    } else {
      out += c;
    }
  }
  return out + "\"";
}
}  // namespace

std::string to_toml(const VehicleFile& v) {
  const auto& e = v.estimator;
  const auto& k = v.kalman;
  std::string s;
  s += fmt::format("name = {}\nsample_period_s = {:.17g}\n\n", toml_string(v.name),
                   e.sample_period_s);
  s += "[vehicle]\n";
  s += fmt::format("mass_kg = {:.17g}\n", e.vehicle.mass_kg);
  s += fmt::format("yaw_inertia_kgm2 = {:.17g}\n", e.vehicle.yaw_inertia_kgm2);
  s += fmt::format("cog_to_front_axle_m = {:.17g}\n", e.vehicle.cog_to_front_axle_m);
  s += fmt::format("cog_to_rear_axle_m = {:.17g}\n", e.vehicle.cog_to_rear_axle_m);
  s += fmt::format("cornering_stiffness_front_npr = {:.17g}\n",
                   e.vehicle.cornering_stiffness_front_npr);
  s += fmt::format("cornering_stiffness_rear_npr = {:.17g}\n",
                   e.vehicle.cornering_stiffness_rear_npr);
  s += fmt::format("steering_ratio = {:.17g}\n\n", e.vehicle.steering_ratio);
  s += "[factor_noise]\n";
  s += fmt::format("beta_dynamics_rad = {:.17g}\n", e.noise.beta_dynamics_rad);
  s += fmt::format("yaw_rate_dynamics_radps = {:.17g}\n", e.noise.yaw_rate_dynamics_radps);
  s += fmt::format("yaw_rate_meas_radps = {:.17g}\n", e.noise.yaw_rate_meas_radps);
  s += fmt::format("lateral_accel_mps2 = {:.17g}\n", e.noise.lateral_accel_mps2);
  s += fmt::format("initial_prior = {:.17g}\n", e.noise.initial_prior);
  s += fmt::format("window_prior = {:.17g}\n\n", e.noise.window_prior);
  s += "[limits]\n";
  s += fmt::format("min_speed_mps = {:.17g}\n", e.limits.min_speed_mps);
  s += fmt::format("max_speed_mps = {:.17g}\n", e.limits.max_speed_mps);
  s += fmt::format("max_steering_angle_rad = {:.17g}\n", e.limits.max_steering_angle_rad);
  s += fmt::format("max_lateral_accel_mps2 = {:.17g}\n", e.limits.max_lateral_accel_mps2);
  s += fmt::format("max_yaw_rate_radps = {:.17g}\n\n", e.limits.max_yaw_rate_radps);
  s += "[kalman]\n";
  s += fmt::format("process_noise = \"{}\"\n",
                   k.process_noise == core::ProcessNoiseModel::kSteering ? "steering" : "diagonal");
  s += fmt::format("steering_noise_rad = {:.17g}\n", k.steering_noise_rad);
  s += fmt::format("beta_process_rad = {:.17g}\n", k.beta_process_rad);
  s += fmt::format("yaw_rate_process_radps = {:.17g}\n", k.yaw_rate_process_radps);
  s += fmt::format("lateral_accel_meas_mps2 = {:.17g}\n", k.lateral_accel_meas_mps2);
  s += fmt::format("yaw_rate_meas_radps = {:.17g}\n", k.yaw_rate_meas_radps);
  s += fmt::format("initial_sigma = {:.17g}\n", k.initial_sigma);
  if (v.has_tyre) {
    s += "\n[tyre]\n";
    const struct {
      const char* axle;
      const TyreAxle* a;
    } axles[] = {{"front", &v.tyre.front}, {"rear", &v.tyre.rear}};
    for (const auto& ax : axles) {
      s += fmt::format("{0}_b = {1:.17g}\n{0}_c = {2:.17g}\n{0}_e = {3:.17g}\n{0}_mu = {4:.17g}\n",
                       ax.axle, ax.a->b, ax.a->c, ax.a->e, ax.a->mu);
    }
  }
  if (v.has_simulation) {
    const SimulationSettings& m = v.simulation;
    s += "\n[simulation]\n";
    s += fmt::format("cog_height_m = {:.17g}\n", m.cog_height_m);
    s += fmt::format("roll_gradient_radpmps2 = {:.17g}\n", m.roll_gradient_radpmps2);
    s += fmt::format("integration_step_s = {:.17g}\n", m.integration_step_s);
    s += fmt::format("steering_rate_limit_radps = {:.17g}\n", m.steering_rate_limit_radps);
    s += fmt::format("seed = {:.17g}\n", m.seed);
  }
  if (v.has_sensors) {
    s += "\n[sensors]\n";
    SensorSettings copy = v.sensors;
    for (const SensorSpec& sp : sensor_specs(&copy)) {
      const SensorKeyNames n = sensor_keys(sp.signal, sp.unit);
      s += fmt::format("{} = {:.17g}\n{} = {:.17g}\n{} = {:.17g}\n{} = {:.17g}\n{} = {:.17g}\n",
                       n.noise, sp.channel->noise, n.bias, sp.channel->bias, n.quantum,
                       sp.channel->quantum, n.delay, sp.channel->delay_s, n.cycle,
                       sp.channel->cycle_s);
    }
  }
  if (v.has_nonlinear) {
    const NonlinearSettings& n = v.nonlinear;
    s += "\n[nonlinear]\n";
    if (n.tyre_mu) s += fmt::format("tyre_mu = {:.17g}\n", *n.tyre_mu);
    s += fmt::format("gauss_newton_iterations = {:.17g}\n", n.gauss_newton_iterations);
    s += fmt::format("lateral_accel_gain = {:.17g}\n", n.lateral_accel_gain);
    s += fmt::format("force_error_fraction = {:.17g}\n", n.force_error_fraction);
    s += fmt::format("force_error_quadratic = {:.17g}\n", n.force_error_quadratic);
    s += fmt::format("stiffness_walk = {:.17g}\n", n.stiffness_walk);
    s += fmt::format("stiffness_initial = {:.17g}\n", n.stiffness_initial);
    s += fmt::format("beta_dynamics_rad = {:.17g}\n", n.noise.beta_dynamics_rad);
    s += fmt::format("yaw_rate_dynamics_radps = {:.17g}\n", n.noise.yaw_rate_dynamics_radps);
    s += fmt::format("yaw_rate_meas_radps = {:.17g}\n", n.noise.yaw_rate_meas_radps);
    s += fmt::format("lateral_accel_mps2 = {:.17g}\n", n.noise.lateral_accel_mps2);
    s += fmt::format("initial_prior = {:.17g}\n", n.noise.initial_prior);
    s += fmt::format("window_prior = {:.17g}\n", n.noise.window_prior);
  }
  if (v.has_model_band || v.road_mu) {
    // Without a band of its own (a file built in code with only road_mu) the table states the
    // defaults such a file runs with.
    const ModelBand band = v.has_model_band ? v.model_band : ModelBand{};
    s += "\n[monitor]\n";
    s += fmt::format("model_sigma_base_rad = {:.17g}\n", band.base_rad);
    s += fmt::format("model_sigma_rear_slip_fraction = {:.17g}\n", band.rear_slip_fraction);
    if (v.road_mu) s += fmt::format("road_mu = {:.17g}\n", *v.road_mu);
  }
  if (v.has_blend) {
    s += "\n[blend]\n";
    s += fmt::format("linear_weight = {:.17g}\n", v.blend_linear_weight);
    s += fmt::format("sigma_power = {}\n", v.blend_sigma_power);
  }
  if (v.has_ay_offset) {
    s += "\n[ay_offset]\n";
    s += fmt::format("offset_walk_mps2 = {:.17g}\n", v.ay_offset.offset_walk_mps2);
    s += fmt::format("offset_initial_mps2 = {:.17g}\n", v.ay_offset.offset_initial_mps2);
  }
  return s;
}

}  // namespace sideslip::host
