#include "host/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include <fmt/format.h>

#include "host/csv_output.hpp"

namespace sideslip::host {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSteeringLagS = 0.02;   // steering actuator time constant
constexpr double kMaxSteerCmdRad = 0.5;  // road-wheel command limit
constexpr double kSpeedGainPerS = 1.5;   // speed controller: a_x = k (u_ref - u)
constexpr double kMaxAccelMps2 = 3.0;
constexpr double kMaxDecelMps2 = 6.0;
constexpr double kPathSpacingM = 0.25;

std::uint64_t splitmix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

std::uint64_t rotl(std::uint64_t x, unsigned k) {
  return (x << k) | (x >> (64U - k));
}
}  // namespace

double magic_formula(const TyreAxle& a, double alpha_rad, double fz_n) {
  const double d = a.mu * fz_n;
  const double ba = a.b * alpha_rad;
  return d * std::sin(a.c * std::atan(ba - a.e * (ba - std::atan(ba))));
}

Prng::Prng(std::uint64_t seed) : s_{} {
  std::uint64_t x = seed;
  for (std::uint64_t& w : s_) w = splitmix64(&x);
}

std::uint64_t Prng::next_u64() {
  const std::uint64_t result = rotl(s_[1] * 5U, 7U) * 9U;
  const std::uint64_t t = s_[1] << 17U;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45U);
  return result;
}

double Prng::uniform() {
  // 53 random bits, shifted by half an ulp so 0 never occurs.
  return (static_cast<double>(next_u64() >> 11U) + 0.5) * (1.0 / 9007199254740992.0);
}

double Prng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform();
  const double u2 = uniform();
  const double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return rad * std::cos(2.0 * kPi * u2);
}

ManoeuvreKind parse_manoeuvre(const std::string& name) {
  if (name == "circle") return ManoeuvreKind::kCircle;
  if (name == "step-steer") return ManoeuvreKind::kStepSteer;
  if (name == "sine-dwell") return ManoeuvreKind::kSineWithDwell;
  if (name == "lane-change") return ManoeuvreKind::kLaneChange;
  if (name == "lap") return ManoeuvreKind::kLap;
  throw InputError(fmt::format(
      "option --manoeuvre: '{}' is not one of circle, step-steer, sine-dwell, lane-change, lap",
      name));
}

std::string manoeuvre_name(ManoeuvreKind k) {
  switch (k) {
    case ManoeuvreKind::kCircle:
      return "circle";
    case ManoeuvreKind::kStepSteer:
      return "step-steer";
    case ManoeuvreKind::kSineWithDwell:
      return "sine-dwell";
    case ManoeuvreKind::kLaneChange:
      return "lane-change";
    case ManoeuvreKind::kLap:
      break;
  }
  return "lap";
}

namespace {

// A reference path for the path-following driver (pure pursuit).
struct Path {
  std::vector<double> x, y, s, speed;  // speed: reference speed profile (m/s)
  bool closed{false};
  double lap_length{0};
};

void finish_path(Path* p) {
  p->s.assign(p->x.size(), 0.0);
  for (std::size_t i = 1; i < p->x.size(); ++i) {
    p->s[i] = p->s[i - 1] + std::hypot(p->x[i] - p->x[i - 1], p->y[i] - p->y[i - 1]);
  }
}

// ISO 3888-1 style double lane change: 15 m entry, 30 m offset transition,
// 25 m in the offset lane, 25 m transition back, exit; offset 3.5 m. The
// centre line is a raised-cosine blend (continuous curvature at the joins of
// each transition's ends: zero slope there).
Path lane_change_path(double speed_mps) {
  Path p;
  const double offset = 3.5;
  auto y_of = [&](double x) {
    if (x < 15.0) return 0.0;
    if (x < 45.0) return 0.5 * offset * (1.0 - std::cos(kPi * (x - 15.0) / 30.0));
    if (x < 70.0) return offset;
    if (x < 95.0) return 0.5 * offset * (1.0 + std::cos(kPi * (x - 70.0) / 25.0));
    return 0.0;
  };
  for (double x = -80.0; x <= 400.0; x += kPathSpacingM) {
    p.x.push_back(x);
    p.y.push_back(y_of(x));
  }
  finish_path(&p);
  p.speed.assign(p.x.size(), speed_mps);
  return p;
}

// A closed track: r(theta) = R0 (1 + 0.25 cos 2 theta + 0.12 sin 3 theta),
// driven anticlockwise; long fast bends, a tighter hairpin-like end and an
// S-bend. The reference speed keeps |a_y| <= ay_limit with braking and
// acceleration limits (forward/backward passes over two laps).
Path lap_path(double vmax_mps, double ay_limit) {
  Path p;
  const double r0 = 120.0;
  const int n = 8000;
  for (int i = 0; i <= n; ++i) {
    const double th = 2.0 * kPi * static_cast<double>(i) / n;
    const double rr = r0 * (1.0 + 0.25 * std::cos(2.0 * th) + 0.12 * std::sin(3.0 * th));
    p.x.push_back(rr * std::cos(th));
    p.y.push_back(rr * std::sin(th));
  }
  // Resample by arc length, then append a second lap so the driver can look ahead past the line.
  Path raw = p;
  finish_path(&raw);
  const double len = raw.s.back();
  Path q;
  q.closed = true;
  q.lap_length = len;
  std::size_t j = 0;
  const auto m = static_cast<std::size_t>(std::floor(len / kPathSpacingM));
  for (std::size_t lap = 0; lap < 2; ++lap) {
    j = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double s = static_cast<double>(i) * kPathSpacingM;
      while (j + 1 < raw.s.size() && raw.s[j + 1] < s) ++j;
      const double w = (s - raw.s[j]) / (raw.s[j + 1] - raw.s[j]);
      q.x.push_back(raw.x[j] + w * (raw.x[j + 1] - raw.x[j]));
      q.y.push_back(raw.y[j] + w * (raw.y[j + 1] - raw.y[j]));
    }
  }
  finish_path(&q);
  const std::size_t total = q.x.size();
  std::vector<double> kappa(total, 0.0);
  const std::size_t st = 8;  // curvature over +-2 m
  for (std::size_t i = 0; i < total; ++i) {
    const std::size_t a = (i + total - st) % total;
    const std::size_t b = (i + st) % total;
    const double ax = q.x[i] - q.x[a];
    const double ay = q.y[i] - q.y[a];
    const double bx = q.x[b] - q.x[i];
    const double by = q.y[b] - q.y[i];
    const double cross = ax * by - ay * bx;
    const double la = std::hypot(ax, ay);
    const double lb = std::hypot(bx, by);
    const double lc = std::hypot(q.x[b] - q.x[a], q.y[b] - q.y[a]);
    kappa[i] = 2.0 * cross / (la * lb * lc);
  }
  q.speed.assign(total, vmax_mps);
  for (std::size_t i = 0; i < total; ++i) {
    const double k = std::fabs(kappa[i]);
    if (k > 1e-6) q.speed[i] = std::min(vmax_mps, std::sqrt(ay_limit / k));
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = total - 1; i-- > 0;) {  // braking: u_i^2 <= u_{i+1}^2 + 2 a ds
      q.speed[i] = std::min(q.speed[i],
                            std::sqrt(q.speed[i + 1] * q.speed[i + 1] + 2.0 * 2.5 * kPathSpacingM));
    }
    q.speed[total - 1] = std::min(q.speed[total - 1], q.speed[0]);
    for (std::size_t i = 1; i < total; ++i) {
      q.speed[i] = std::min(q.speed[i],
                            std::sqrt(q.speed[i - 1] * q.speed[i - 1] + 2.0 * 2.0 * kPathSpacingM));
    }
    q.speed[0] = std::min(q.speed[0], q.speed[total - 1]);
  }
  return q;
}

struct Vehicle {
  double m, jz, lf, lr, h, roll_gradient, rate_limit, understeer_gradient;
  TyreAxle front, rear;
};

using StateVec = std::array<double, 7>;  // u, v, r, psi, X, Y, delta
enum : std::size_t { kU, kV, kR, kPsi, kX, kY, kDelta };

struct Forces {
  double alpha_f, alpha_r, fz_f, fz_r, fy_f, fy_r, ay;
};

Forces forces(const Vehicle& c, const StateVec& x, double ax) {
  Forces f{};
  const double l = c.lf + c.lr;
  f.alpha_f = x[kDelta] - std::atan2(x[kV] + c.lf * x[kR], x[kU]);
  f.alpha_r = -std::atan2(x[kV] - c.lr * x[kR], x[kU]);
  f.fz_f = c.m * (kGravity * c.lr - c.h * ax) / l;
  f.fz_r = c.m * (kGravity * c.lf + c.h * ax) / l;
  f.fy_f = magic_formula(c.front, f.alpha_f, std::max(f.fz_f, 0.0));
  f.fy_r = magic_formula(c.rear, f.alpha_r, std::max(f.fz_r, 0.0));
  f.ay = (f.fy_f * std::cos(x[kDelta]) + f.fy_r) / c.m;
  return f;
}

StateVec derivative(const Vehicle& c, const StateVec& x, double ax, double delta_cmd) {
  const Forces f = forces(c, x, ax);
  StateVec d{};
  d[kU] = ax;
  d[kV] = f.ay - x[kU] * x[kR];
  d[kR] = (c.lf * f.fy_f * std::cos(x[kDelta]) - c.lr * f.fy_r) / c.jz;
  d[kPsi] = x[kR];
  d[kX] = x[kU] * std::cos(x[kPsi]) - x[kV] * std::sin(x[kPsi]);
  d[kY] = x[kU] * std::sin(x[kPsi]) + x[kV] * std::cos(x[kPsi]);
  d[kDelta] = std::clamp((delta_cmd - x[kDelta]) / kSteeringLagS, -c.rate_limit, c.rate_limit);
  return d;
}

StateVec rk4(const Vehicle& c, const StateVec& x, double ax, double dc, double h) {
  auto add = [](const StateVec& a, const StateVec& b, double s) {
    StateVec r{};
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + s * b[i];
    return r;
  };
  const StateVec k1 = derivative(c, x, ax, dc);
  const StateVec k2 = derivative(c, add(x, k1, 0.5 * h), ax, dc);
  const StateVec k3 = derivative(c, add(x, k2, 0.5 * h), ax, dc);
  const StateVec k4 = derivative(c, add(x, k3, h), ax, dc);
  StateVec r{};
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  return r;
}

// Pure-pursuit driver with the understeer feed-forward delta = (L + K u^2) kappa.
class PathDriver {
 public:
  explicit PathDriver(Path p) : path_(std::move(p)) {}
  const Path& path() const { return path_; }

  void command(const Vehicle& c, const StateVec& x, double* delta_cmd, double* u_ref) {
    // Nearest point: search a window ahead of the last one (the car moves forward).
    const std::size_t n = path_.x.size();
    std::size_t best = hint_;
    double best_d = std::numeric_limits<double>::max();
    const std::size_t lo = hint_ > 40 ? hint_ - 40 : 0;
    const std::size_t hi = std::min(n, hint_ + 400);
    for (std::size_t i = lo; i < hi; ++i) {
      const double d = std::hypot(path_.x[i] - x[kX], path_.y[i] - x[kY]);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    hint_ = best;
    const double lookahead = std::max(5.0, 0.8 * x[kU]);
    const auto steps = static_cast<std::size_t>(lookahead / kPathSpacingM);
    const std::size_t t = std::min(n - 1, best + steps);
    const double dx = path_.x[t] - x[kX];
    const double dy = path_.y[t] - x[kY];
    const double ly = -std::sin(x[kPsi]) * dx + std::cos(x[kPsi]) * dy;
    const double l2 = dx * dx + dy * dy;
    const double kappa = 2.0 * ly / std::max(l2, 1.0);
    const double wheelbase = c.lf + c.lr;
    *delta_cmd = (wheelbase + c.understeer_gradient * x[kU] * x[kU]) * kappa;
    // Reference speed previewed 1 s ahead so the controller brakes in time.
    const auto preview = static_cast<std::size_t>(1.0 * x[kU] / kPathSpacingM);
    *u_ref = path_.speed[std::min(n - 1, best + preview)];
  }
  std::size_t progress() const { return hint_; }

 private:
  Path path_;
  std::size_t hint_{0};
};

double sine_with_dwell(double t, double start, double amp, double freq, double dwell) {
  const double tau = t - start;
  const double period = 1.0 / freq;
  if (tau < 0.0) return 0.0;
  if (tau < 0.75 * period) return amp * std::sin(2.0 * kPi * freq * tau);
  if (tau < 0.75 * period + dwell) return -amp;
  if (tau < period + dwell) return amp * std::sin(2.0 * kPi * freq * (tau - dwell));
  return 0.0;
}

// Sample-and-hold sensor with delay, bias, noise and quantisation.
class SensorModel {
 public:
  SensorModel(const SensorChannel& c, double h, std::uint64_t seed)
      : c_(c),
        rng_(seed),
        cycle_steps_(std::max<long>(1, std::lround(c.cycle_s / h))),
        delay_steps_(std::lround(c.delay_s / h)) {}

  // history[j] is the true value at integration step j; step is the current one.
  double read(const std::vector<double>& history, long step) {
    const long cycle = step / cycle_steps_;
    if (cycle != last_cycle_) {
      last_cycle_ = cycle;
      const long src = std::max(0L, cycle * cycle_steps_ - delay_steps_);
      double v = history[static_cast<std::size_t>(src)] + c_.bias;
      if (c_.noise > 0.0) v += c_.noise * rng_.normal();
      if (c_.quantum > 0.0) v = c_.quantum * std::round(v / c_.quantum);
      value_ = v;
    }
    return value_;
  }

 private:
  SensorChannel c_;
  Prng rng_;
  long cycle_steps_;
  long delay_steps_;
  long last_cycle_{-1};
  double value_{0};
};

}  // namespace

SimulatedDrive simulate(const VehicleFile& vf, const ManoeuvreSpec& spec) {
  if (!vf.has_tyre) {
    throw InputError(
        "vehicle file: missing table [tyre] (the simulator needs the Magic Formula per axle)");
  }
  const auto& vp = vf.estimator.vehicle;
  Vehicle c{};
  c.m = vp.mass_kg;
  c.jz = vp.yaw_inertia_kgm2;
  c.lf = vp.cog_to_front_axle_m;
  c.lr = vp.cog_to_rear_axle_m;
  c.h = vf.simulation.cog_height_m;
  c.roll_gradient = vf.simulation.roll_gradient_radpmps2;
  c.rate_limit = vf.simulation.steering_rate_limit_radps;
  c.front = vf.tyre.front;
  c.rear = vf.tyre.rear;
  const double l = c.lf + c.lr;
  // Driver's understeer gradient from the tyres' linear stiffness at static load.
  const double cf = c.front.b * c.front.c * c.front.mu * c.m * kGravity * c.lr / l;
  const double cr = c.rear.b * c.rear.c * c.rear.mu * c.m * kGravity * c.lf / l;
  c.understeer_gradient = c.m / l * (c.lr / cf - c.lf / cr);

  const double dt = vf.estimator.sample_period_s;
  const double h = vf.simulation.integration_step_s;
  const long substeps = std::lround(dt / h);

  // Manoeuvre defaults (docs/simulator.md).
  double speed = spec.speed_mps;
  double amp = spec.steer_amplitude_rad;
  double duration = spec.duration_s;
  double ramp = spec.steer_ramp_radps;
  std::unique_ptr<PathDriver> driver;
  switch (spec.kind) {
    case ManoeuvreKind::kCircle:
      if (speed <= 0) speed = 20.0;
      if (ramp < 0) ramp = 0.0015;
      if (duration <= 0) duration = 60.0;
      break;
    case ManoeuvreKind::kStepSteer:
      if (speed <= 0) speed = 80.0 / 3.6;
      if (amp == 0) amp = 0.03;
      if (duration <= 0) duration = 8.0;
      break;
    case ManoeuvreKind::kSineWithDwell:
      if (speed <= 0) speed = 80.0 / 3.6;
      if (amp == 0) amp = 0.05;
      if (duration <= 0) duration = 6.0;
      break;
    case ManoeuvreKind::kLaneChange:
      if (speed <= 0) speed = 60.0 / 3.6;
      if (duration <= 0) duration = 14.0;
      driver = std::make_unique<PathDriver>(lane_change_path(speed));
      break;
    case ManoeuvreKind::kLap: {
      if (speed <= 0) speed = 35.0;
      if (!(spec.lap_lateral_accel_mps2 >= 0.0 && spec.lap_lateral_accel_mps2 <= 15.0)) {
        throw InputError(fmt::format("lap lateral acceleration {} is outside [0, 15] m/s^2",
                                     spec.lap_lateral_accel_mps2));
      }
      driver = std::make_unique<PathDriver>(
          lap_path(speed, spec.lap_lateral_accel_mps2 > 0.0 ? spec.lap_lateral_accel_mps2 : 5.5));
      if (duration <= 0) {
        const Path& p = driver->path();
        double lap_time = 0;
        for (std::size_t i = 1; i < p.x.size() / 2; ++i) lap_time += kPathSpacingM / p.speed[i];
        duration = std::ceil(lap_time) + 1.0;
      }
      break;
    }
  }
  if (!(speed >= 3.0 && speed <= 80.0)) {
    throw InputError(fmt::format("option --speed-mps: {} is outside 3..80 m/s", speed));
  }
  if (!(duration > 0 && duration <= 3600.0)) {
    throw InputError(fmt::format("option --duration-s: {} is outside (0, 3600] s", duration));
  }
  if (!(std::fabs(amp) <= kMaxSteerCmdRad)) {
    throw InputError(
        fmt::format("option --steer-rad: {} is outside +-{} rad", amp, kMaxSteerCmdRad));
  }

  StateVec x{};
  x[kU] = driver ? driver->path().speed[0] : speed;
  if (driver) {
    const Path& p = driver->path();
    x[kX] = p.x[0];
    x[kY] = p.y[0];
    x[kPsi] = std::atan2(p.y[1] - p.y[0], p.x[1] - p.x[0]);
    if (spec.kind == ManoeuvreKind::kLaneChange) {
      x[kX] = -50.0;
      x[kY] = 0.0;
      x[kPsi] = 0.0;
    }
  }
  const auto n_out = static_cast<std::size_t>(std::floor(duration / dt + 0.5)) + 1U;

  const std::uint64_t seed = static_cast<std::uint64_t>(vf.simulation.seed);
  std::uint64_t seq = seed;
  SensorModel s_speed(vf.sensors.speed, h, splitmix64(&seq));
  SensorModel s_ay(vf.sensors.lateral_accel, h, splitmix64(&seq));
  SensorModel s_yaw(vf.sensors.yaw_rate, h, splitmix64(&seq));
  SensorModel s_steer(vf.sensors.steering, h, splitmix64(&seq));
  std::vector<double> hist_u, hist_ay, hist_r, hist_delta;
  const std::size_t hist_len = n_out * static_cast<std::size_t>(substeps) + 1U;
  hist_u.reserve(hist_len);
  hist_ay.reserve(hist_len);
  hist_r.reserve(hist_len);
  hist_delta.reserve(hist_len);

  double ax = 0.0;
  double delta_cmd = 0.0;
  auto record_history = [&](const StateVec& s) {
    const Forces f = forces(c, s, ax);
    const double phi = c.roll_gradient * f.ay;
    hist_u.push_back(s[kU]);
    hist_ay.push_back(f.ay * std::cos(phi) + kGravity * std::sin(phi));
    hist_r.push_back(s[kR]);
    hist_delta.push_back(s[kDelta]);
  };

  auto driver_command = [&](double t) {
    double u_ref = speed;
    switch (spec.kind) {
      case ManoeuvreKind::kCircle:
        delta_cmd = amp + ramp * std::max(0.0, t - 2.0);
        break;
      case ManoeuvreKind::kStepSteer:
        // ISO 7401 style: ramp to the step in 0.1 s at t = 1 s, back to zero at 5 s.
        delta_cmd = amp * std::clamp((t - 1.0) / 0.1, 0.0, 1.0) *
                    (1.0 - std::clamp((t - 5.0) / 0.1, 0.0, 1.0));
        break;
      case ManoeuvreKind::kSineWithDwell:
        delta_cmd = sine_with_dwell(t, 1.0, amp, 0.7, 0.5);
        break;
      case ManoeuvreKind::kLaneChange:
      case ManoeuvreKind::kLap:
        driver->command(c, x, &delta_cmd, &u_ref);
        break;
    }
    delta_cmd = std::clamp(delta_cmd, -kMaxSteerCmdRad, kMaxSteerCmdRad);
    ax = std::clamp(kSpeedGainPerS * (u_ref - x[kU]), -kMaxDecelMps2, kMaxAccelMps2);
  };

  SimulatedDrive out;
  driver_command(0.0);
  x[kDelta] = delta_cmd;  // start in the commanded steady steering position
  record_history(x);
  Dataset& d = out.measured;
  for (std::size_t k = 0; k < n_out; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (k > 0) driver_command(t);
    const Forces f = forces(c, x, ax);
    TruthRow row{};
    row.t_s = t;
    row.u_mps = x[kU];
    row.v_mps = x[kV];
    row.yaw_rate_radps = x[kR];
    row.beta_rad = std::atan2(x[kV], x[kU]);
    row.lateral_accel_mps2 = f.ay;
    row.long_accel_mps2 = ax;
    row.steering_rad = x[kDelta];
    row.x_m = x[kX];
    row.y_m = x[kY];
    row.psi_rad = x[kPsi];
    row.alpha_front_rad = f.alpha_f;
    row.alpha_rear_rad = f.alpha_r;
    row.force_front_n = f.fy_f;
    row.force_rear_n = f.fy_r;
    row.load_front_n = f.fz_f;
    row.load_rear_n = f.fz_r;
    if (!(std::fabs(row.beta_rad) < 0.35) || !(x[kU] > 2.0) || !std::isfinite(x[kR])) {
      throw InputError(fmt::format(
          "simulate: {} left the valid range at t = {:.2f} s (|beta| = {:.1f} deg, u = {:.1f} "
          "m/s): lower the speed or the steering amplitude",
          manoeuvre_name(spec.kind), t, std::fabs(row.beta_rad) * 180.0 / kPi, x[kU]));
    }
    out.truth.push_back(row);
    const long step = static_cast<long>(k) * substeps;
    d.t_s.push_back(t);
    d.speed_mps.push_back(s_speed.read(hist_u, step));
    d.lateral_accel_mps2.push_back(s_ay.read(hist_ay, step));
    d.yaw_rate_radps.push_back(s_yaw.read(hist_r, step));
    d.steering_angle_rad.push_back(s_steer.read(hist_delta, step));
    d.beta_true_rad.push_back(row.beta_rad);
    if (k + 1 == n_out) break;
    for (long i = 0; i < substeps; ++i) {
      x = rk4(c, x, ax, delta_cmd, h);
      record_history(x);
    }
  }
  return out;
}

std::string format_truth_csv(const std::vector<TruthRow>& truth) {
  std::string s =
      "t_s,u_mps,v_mps,yaw_rate_radps,beta_rad,lateral_accel_mps2,long_accel_mps2,steering_rad,"
      "x_m,y_m,psi_rad,alpha_front_rad,alpha_rear_rad,force_front_n,force_rear_n,load_front_n,"
      "load_rear_n\n";
  for (const TruthRow& r : truth) {
    s += fmt::format(
        "{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},"
        "{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}\n",
        r.t_s, r.u_mps, r.v_mps, r.yaw_rate_radps, r.beta_rad, r.lateral_accel_mps2,
        r.long_accel_mps2, r.steering_rad, r.x_m, r.y_m, r.psi_rad, r.alpha_front_rad,
        r.alpha_rear_rad, r.force_front_n, r.force_rear_n, r.load_front_n, r.load_rear_n);
  }
  return s;
}

void write_simulated_drive(const std::filesystem::path& dir, const SimulatedDrive& d) {
  write_dataset(dir, d.measured);
  write_text_file(dir / "truth.csv", format_truth_csv(d.truth));
  // Hook: a CAN-log writer (dbc/ + tools/canlog) takes the same d.measured
  // samples and is called here once it exists.
}

}  // namespace sideslip::host
