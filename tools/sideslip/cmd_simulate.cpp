// sideslip simulate: a nonlinear single-track drive with sensor models, written
// as a Stanford-layout folder plus truth.csv (docs/simulator.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/output_file.hpp"
#include "host/simulator.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct SimulateArgs {
  std::string vehicle;
  std::string manoeuvre = "lap";
  std::string output;
  host::ManoeuvreSpec spec;
  std::optional<double> seed;
};

void run(const SimulateArgs& a) {
  host::VehicleFile vehicle = host::load_vehicle_file(a.vehicle);
  if (!vehicle.has_tyre) {
    throw host::InputError(
        fmt::format("{}:0: missing table [tyre] (simulate needs the Magic Formula per axle; see "
                    "vehicles/demo_sedan.toml)",
                    a.vehicle));
  }
  if (a.seed) {
    if (!(*a.seed >= 0 && *a.seed <= 9007199254740992.0 && *a.seed == std::floor(*a.seed))) {
      throw host::InputError(fmt::format("option --seed: {} is not an integer >= 0", *a.seed));
    }
    vehicle.simulation.seed = *a.seed;
  }
  host::ManoeuvreSpec spec = a.spec;
  spec.kind = host::parse_manoeuvre(a.manoeuvre);
  const host::SimulatedDrive d = host::simulate(vehicle, spec);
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
  cmd->add_option("--speed-mps", args->spec.speed_mps,
                  "speed (lap: top speed); default per manoeuvre");
  cmd->add_option("--steer-rad", args->spec.steer_amplitude_rad,
                  "road-wheel steering amplitude (circle: initial angle)");
  cmd->add_option("--steer-ramp-radps", args->spec.steer_ramp_radps,
                  "circle: road-wheel steering ramp rate");
  cmd->add_option("--duration-s", args->spec.duration_s, "duration; default per manoeuvre");
  cmd->add_option("--lap-lateral-accel-mps2", args->spec.lap_lateral_accel_mps2,
                  "lap: |a_y| the speed profile allows (default 5.5 m/s^2)")
      ->check(CLI::Range(0.5, 15.0));
  cmd->add_option("--seed", args->seed, "override [simulation] seed");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
