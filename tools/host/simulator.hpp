// Nonlinear single-track vehicle simulator for synthetic drives with a known
// sideslip angle (`sideslip simulate`, docs/simulator.md).
//
// Model (body frame, CoG): states u, v, r, psi, X, Y and the road-wheel angle
// delta (rate-limited actuator). Axle lateral forces from the Pacejka Magic
// Formula F = D sin(C atan(B a - E (B a - atan(B a)))), D = mu Fz, with static
// axle loads plus longitudinal load transfer (Fz_f = m (g lr - h a_x) / L);
// lateral load transfer is not modelled (a single track has no left/right).
//   alpha_f = delta - atan2(v + lf r, u),   alpha_r = -atan2(v - lr r, u)
//   v' = (Fy_f cos(delta) + Fy_r) / m - u r,  r' = (lf Fy_f cos(delta) - lr Fy_r) / Jz
//   u' = a_x from a speed controller (drive/brake force assumed to follow it)
// RK4 at integration_step_s (1 ms), driver and outputs at sample_period_s
// (10 ms). Sensors per signal: delay, cycle time (sample-and-hold), bias,
// white Gaussian noise from a seeded xoshiro256** + Box-Muller written here
// (std::normal_distribution is implementation-defined), quantisation.
// Everything is deterministic: same vehicle file, manoeuvre and seed ->
// byte-identical output.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"

namespace sideslip::host {

constexpr double kGravity = 9.80665;

// Pacejka Magic Formula lateral force (N) at slip angle alpha_rad and load fz_n.
double magic_formula(const TyreAxle& a, double alpha_rad, double fz_n);

// Deterministic PRNG: xoshiro256** seeded by splitmix64; normals by Box-Muller.
class Prng {
 public:
  explicit Prng(std::uint64_t seed);
  std::uint64_t next_u64();
  double uniform();  // (0, 1), never 0
  double normal();   // N(0, 1)

 private:
  std::uint64_t s_[4];
  double spare_{0};
  bool has_spare_{false};
};

enum class ManoeuvreKind { kCircle, kStepSteer, kSineWithDwell, kLaneChange, kLap };

struct ManoeuvreSpec {
  ManoeuvreKind kind{ManoeuvreKind::kLap};
  double speed_mps{0};            // 0: the manoeuvre's default
  double steer_amplitude_rad{0};  // road-wheel; 0: default (circle: initial steer)
  double steer_ramp_radps{-1};    // circle only; < 0: default ramp
  double duration_s{0};           // 0: default
  // lap only: |a_y| the reference speed profile allows; 0: default 5.5 m/s^2
  // (the zoo scales it to the car's friction, tools/host/zoo.hpp).
  double lap_lateral_accel_mps2{0};
};

// Parses "circle" | "step-steer" | "sine-dwell" | "lane-change" | "lap".
ManoeuvreKind parse_manoeuvre(const std::string& name);
std::string manoeuvre_name(ManoeuvreKind k);

// Ground truth at each output sample.
struct TruthRow {
  double t_s, u_mps, v_mps, yaw_rate_radps, beta_rad, lateral_accel_mps2, long_accel_mps2,
      steering_rad, x_m, y_m, psi_rad, alpha_front_rad, alpha_rear_rad, force_front_n, force_rear_n,
      load_front_n, load_rear_n;
};

struct SimulatedDrive {
  std::vector<TruthRow> truth;
  Dataset measured;  // sensor outputs in the Stanford layout, beta_true = truth beta
};

// Throws InputError if the vehicle file lacks [tyre] or the manoeuvre is
// infeasible (e.g. the car leaves the speed range).
SimulatedDrive simulate(const VehicleFile& vehicle, const ManoeuvreSpec& manoeuvre);

// Writes the Stanford-layout folder (t, vx, ayCG, yawRate, delta, beta_true)
// and truth.csv. The hook for further outputs (e.g. a CAN log through dbc/)
// is a function of the same SimulatedDrive: add it next to this one.
void write_simulated_drive(const std::filesystem::path& dir, const SimulatedDrive& d);

std::string format_truth_csv(const std::vector<TruthRow>& truth);

}  // namespace sideslip::host
