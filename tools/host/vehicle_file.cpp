#include "host/vehicle_file.hpp"

#include <fstream>
#include <map>
#include <sstream>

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
                std::initializer_list<Key> keys,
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
    *spec.dest = node->value<double>().value_or(0.0);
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
        key != "limits" && key != "kalman") {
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
  // Physical plausibility: name the offending key.
  const core::ParamCheck veh_check = core::validate(est.vehicle);
  if (!veh_check.ok()) {
    throw InputError(
        fmt::format("{}: key 'vehicle.{}' {}", file_label, veh_check.bad_field, veh_check.reason));
  }
  const core::ParamCheck noise_check = core::validate(est.noise);
  if (!noise_check.ok()) {
    throw InputError(fmt::format("{}: key 'factor_noise.{}' {}", file_label, noise_check.bad_field,
                                 noise_check.reason));
  }
  const core::ParamCheck lim_check = core::validate(est.limits);
  if (!lim_check.ok()) {
    throw InputError(
        fmt::format("{}: key 'limits.{}' {}", file_label, lim_check.bad_field, lim_check.reason));
  }
  const core::ParamCheck all = core::validate(est);
  if (!all.ok()) {
    throw InputError(fmt::format("{}: key '{}' {}", file_label, all.bad_field, all.reason));
  }
  const core::ParamCheck kf = core::validate(v.kalman);
  if (!kf.ok()) {
    throw InputError(fmt::format("{}: key 'kalman.{}' {}", file_label, kf.bad_field, kf.reason));
  }
  return v;
}

VehicleFile load_vehicle_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}:0: cannot open vehicle file", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_vehicle_toml(ss.str(), file.string());
}

std::string to_toml(const VehicleFile& v) {
  const auto& e = v.estimator;
  const auto& k = v.kalman;
  std::string s;
  s += fmt::format("name = \"{}\"\nsample_period_s = {:.17g}\n\n", v.name, e.sample_period_s);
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
  return s;
}

}  // namespace sideslip::host
