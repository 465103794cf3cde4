// sideslip simulate: a nonlinear single-track drive with sensor models, written
// as a Stanford-layout folder plus truth.csv (docs/simulator.md).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/cli_count.hpp"
#include "host/output_file.hpp"
#include "host/simulator.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct SimulateArgs {
  std::string vehicle;
  std::string manoeuvre = "lap";
  std::string output;
  // Unset unless given: the simulator's spec reads 0 / negative as "the manoeuvre's default",
  // so a value given is checked here (--speed-mps -5 and --duration-s -1 ran the defaults).
  std::optional<double> speed_mps;
  std::optional<double> steer_amplitude_rad;
  std::optional<double> steer_ramp_radps;
  std::optional<double> duration_s;
  std::optional<double> lap_lateral_accel_mps2;
  std::optional<std::uint64_t> seed;
};

// The spec of the options given; a value that the manoeuvre would ignore, or that reads as
// "default", is refused naming the option.
host::ManoeuvreSpec manoeuvre_spec(const SimulateArgs& a) {
  host::ManoeuvreSpec spec;
  spec.kind = host::parse_manoeuvre(a.manoeuvre);
  const bool circle = spec.kind == host::ManoeuvreKind::kCircle;
  const bool open_loop = circle || spec.kind == host::ManoeuvreKind::kStepSteer ||
                         spec.kind == host::ManoeuvreKind::kSineWithDwell;
  if (a.speed_mps) {
    if (!(*a.speed_mps >= 3.0 && *a.speed_mps <= 80.0)) {
      throw host::InputError(
          fmt::format("option --speed-mps: {} is outside 3..80 m/s", *a.speed_mps));
    }
    spec.speed_mps = *a.speed_mps;
  }
  if (a.duration_s) {
    if (!(*a.duration_s > 0.0 && *a.duration_s <= 3600.0)) {
      throw host::InputError(
          fmt::format("option --duration-s: {} is outside (0, 3600] s", *a.duration_s));
    }
    spec.duration_s = *a.duration_s;
  }
  if (a.steer_amplitude_rad) {
    if (!open_loop) {
      throw host::InputError(fmt::format(
          "option --steer-rad: the {} is steered by the path-following driver; only with circle, "
          "step-steer, sine-dwell",
          a.manoeuvre));
    }
    if (*a.steer_amplitude_rad == 0.0 && !circle) {
      throw host::InputError(fmt::format(
          "option --steer-rad: 0 steers nothing (without the option the {} steers its default)",
          a.manoeuvre));
    }
    spec.steer_amplitude_rad = *a.steer_amplitude_rad;  // range: the simulator's check
  }
  if (a.steer_ramp_radps) {
    if (!circle) throw host::InputError("option --steer-ramp-radps: only with circle");
    if (!(*a.steer_ramp_radps >= 0.0 && *a.steer_ramp_radps <= 1.0)) {
      throw host::InputError(fmt::format("option --steer-ramp-radps: {} is outside [0, 1] rad/s",
                                         *a.steer_ramp_radps));
    }
    spec.steer_ramp_radps = *a.steer_ramp_radps;
  }
  if (a.lap_lateral_accel_mps2) {
    if (spec.kind != host::ManoeuvreKind::kLap) {
      throw host::InputError("option --lap-lateral-accel-mps2: only with lap");
    }
    if (!(*a.lap_lateral_accel_mps2 >= 0.5 && *a.lap_lateral_accel_mps2 <= 15.0)) {
      throw host::InputError(
          fmt::format("option --lap-lateral-accel-mps2: {} is outside [0.5, 15] m/s^2",
                      *a.lap_lateral_accel_mps2));
    }
    spec.lap_lateral_accel_mps2 = *a.lap_lateral_accel_mps2;
  }
  return spec;
}

// The folder and the files simulate writes there: refused before anything is written when the
// folder is not one, or a file is the vehicle file (a vehicle file in the folder named t.txt or
// truth.csv was overwritten by the drive).
void check_output(const SimulateArgs& a) {
  if (a.output.empty()) throw host::InputError("option --output: an empty path is no folder");
  std::error_code ec;
  if (std::filesystem::exists(a.output, ec) && !std::filesystem::is_directory(a.output, ec)) {
    throw host::InputError(fmt::format("option --output: {} exists and is not a folder", a.output));
  }
  std::vector<host::NamedPath> outputs;
  for (const char* name : {"t.txt", "vx.txt", "ayCG.txt", "yawRate.txt", "delta.txt",
                           "beta_true.txt", "truth.csv", "can.log"}) {
    outputs.emplace_back("--output", std::filesystem::path(a.output) / name);
  }
  host::refuse_output_clashes(outputs, {{"--vehicle", a.vehicle}}, false);
}

void run(const SimulateArgs& a) {
  check_output(a);
  host::VehicleFile vehicle = host::load_vehicle_file(a.vehicle);
  if (!vehicle.has_tyre) {
    throw host::InputError(
        fmt::format("{}:0: missing table [tyre] (simulate needs the Magic Formula per axle; see "
                    "vehicles/demo_sedan.toml)",
                    a.vehicle));
  }
  if (a.seed) {
    // Read as an integer (as a double, 9007199254740993 became ...992's drive); the vehicle
    // file's seed is a double, exact up to 2^53.
    if (*a.seed > (std::uint64_t{1} << 53U)) {
      throw host::InputError(fmt::format(
          "option --seed: {} is above 2^53 = 9007199254740992 (the largest seed a vehicle file "
          "holds exactly)",
          *a.seed));
    }
    vehicle.simulation.seed = static_cast<double>(*a.seed);
  }
  const host::SimulatedDrive d = host::simulate(vehicle, manoeuvre_spec(a));
  host::write_simulated_drive(a.output, d);
  // The same drive as the bus carries it (dbc/sideslip.dbc): the input of the ECU path.
  const std::vector<canlog::LogFrame> frames = host::convert_to_frames(d.measured, vehicle);
  host::write_file_atomically(
      std::filesystem::path(a.output) / "can.log",
      [&](const std::filesystem::path& p) { canlog::write_candump_file(p.string(), frames); });
  double beta_max = 0;
  double ay_max = 0;
  for (const host::TruthRow& r : d.truth) {
    beta_max = std::max(beta_max, std::fabs(r.beta_rad));
    ay_max = std::max(ay_max, std::fabs(r.lateral_accel_mps2));
  }
  std::printf(
      "simulate %s: %zu samples (%.2f s), max |beta| %.2f deg, max |a_y| %.2f m/s^2 -> %s\n",
      a.manoeuvre.c_str(), d.truth.size(), d.truth.back().t_s, beta_max * 57.29577951308232, ay_max,
      a.output.c_str());
}
}  // namespace

void register_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Simulate a drive (nonlinear single-track, Magic Formula tyres, sensor models)");
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file with a [tyre] table")->required();
  cmd->add_option("--manoeuvre", args->manoeuvre,
                  "circle | step-steer | sine-dwell | lane-change | lap");
  cmd->add_option("--output", args->output, "folder to write (Stanford layout + truth.csv)")
      ->required();
  cmd->add_option("--speed-mps", args->speed_mps, "speed (lap: top speed); default per manoeuvre");
  cmd->add_option("--steer-rad", args->steer_amplitude_rad,
                  "road-wheel steering amplitude (circle: initial angle)");
  cmd->add_option("--steer-ramp-radps", args->steer_ramp_radps,
                  "circle: road-wheel steering ramp rate");
  cmd->add_option("--duration-s", args->duration_s, "duration; default per manoeuvre");
  cmd->add_option("--lap-lateral-accel-mps2", args->lap_lateral_accel_mps2,
                  "lap: |a_y| the speed profile allows (default 5.5 m/s^2)")
      ->check(CLI::Range(0.5, 15.0));  // NaN passes a Range: manoeuvre_spec checks it too
  cmd->add_option("--seed", args->seed, "override [simulation] seed")
      ->check(host::decimal_count());  // strtoull base 0 would read 0x10 as 16
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
