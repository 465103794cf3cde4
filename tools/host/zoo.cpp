#include "host/zoo.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include <fmt/format.h>

#include "host/calibration.hpp"
#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/core/status.hpp"

namespace sideslip::host {

namespace {

constexpr double kRadToDeg = 57.295779513082320876798;
constexpr double kConfidentlyWrongRad = 3.0 / kRadToDeg;

double uniform(Prng* r, double lo, double hi) {
  return lo + (hi - lo) * r->uniform();
}

// Steady-state road-wheel angle for lateral acceleration a at speed u
// (linear single-track: delta = (L + K u^2) a / u^2), the test driver's
// feed-forward from the car's true linear values.
double steer_for(const VehicleFile& v, double a, double u) {
  const auto& p = v.estimator.vehicle;
  const double l = p.cog_to_front_axle_m + p.cog_to_rear_axle_m;
  const double k = p.mass_kg / l *
                   (p.cog_to_rear_axle_m / p.cornering_stiffness_front_npr -
                    p.cog_to_front_axle_m / p.cornering_stiffness_rear_npr);
  return (l + k * u * u) * a / (u * u);
}

}  // namespace

ZooCase make_zoo_case(std::uint64_t seed) {
  Prng r(seed ^ 0x5A00C0DE5EEDULL);
  ZooCase z;
  z.seed = seed;
  VehicleFile& t = z.truth;
  t.name = fmt::format("zoo seed {} (truth)", seed);
  auto& vp = t.estimator.vehicle;
  vp.mass_kg = uniform(&r, 800.0, 2800.0);
  const double wheelbase = uniform(&r, 2.3, 3.2);
  vp.cog_to_front_axle_m = uniform(&r, 0.40, 0.60) * wheelbase;
  vp.cog_to_rear_axle_m = wheelbase - vp.cog_to_front_axle_m;
  const double dynamic_index = uniform(&r, 0.8, 1.2);
  vp.yaw_inertia_kgm2 = dynamic_index * vp.mass_kg * vp.cog_to_front_axle_m * vp.cog_to_rear_axle_m;
  vp.steering_ratio = 16.0;
  // Friction: a road mu, each axle's peak within +-10 % of it (different
  // tyres front and rear), then stiffness per unit load, shape and curvature
  // drawn per axle independently. Low-friction tyres are also softer.
  z.road_mu = uniform(&r, 0.3, 1.2);
  const double k_front = uniform(&r, 9.0, 17.0);      // C_f / Fz_f, 1/rad (dry)
  const double rear_balance = uniform(&r, 1.0, 1.4);  // (C_r / Fz_r) / (C_f / Fz_f)
  const double fz_f = vp.mass_kg * kGravity * vp.cog_to_rear_axle_m / wheelbase;
  const double fz_r = vp.mass_kg * kGravity * vp.cog_to_front_axle_m / wheelbase;
  t.has_tyre = true;
  TyreAxle* axles[2] = {&t.tyre.front, &t.tyre.rear};
  const double k_axle[2] = {k_front, k_front * rear_balance};
  const double fz[2] = {fz_f, fz_r};
  double c_true[2] = {0, 0};
  for (std::size_t i = 0; i < 2; ++i) {
    TyreAxle& a = *axles[i];
    a.mu = std::clamp(z.road_mu * uniform(&r, 0.9, 1.1), 0.3, 1.2);
    a.c = uniform(&r, 1.2, 1.8);
    a.e = uniform(&r, -0.8, 0.5);
    const double k = k_axle[i] * (0.55 + 0.45 * std::min(a.mu, 1.0));
    a.b = k / (a.c * a.mu);
    c_true[i] = a.b * a.c * a.mu * fz[i];
  }
  vp.cornering_stiffness_front_npr = c_true[0];
  vp.cornering_stiffness_rear_npr = c_true[1];
  t.has_simulation = true;
  t.simulation.cog_height_m = uniform(&r, 0.45, 0.75);
  t.simulation.roll_gradient_radpmps2 = uniform(&r, 0.003, 0.012);
  t.simulation.integration_step_s = 0.001;
  t.simulation.steering_rate_limit_radps = 1.0;
  t.simulation.seed = static_cast<double>(seed);
  t.has_sensors = true;
  auto delay = [&](double hi) { return 0.01 * std::round(uniform(&r, 0.0, hi) / 0.01); };
  auto& s = t.sensors;
  s.speed = {uniform(&r, 0.01, 0.05), uniform(&r, -0.05, 0.05), 0.01, delay(0.03), 0.02};
  s.lateral_accel = {uniform(&r, 0.03, 0.2), uniform(&r, -0.15, 0.15), 0.01, delay(0.03), 0.01};
  s.yaw_rate = {uniform(&r, 0.001, 0.006), uniform(&r, -0.004, 0.004), 0.0005, delay(0.03), 0.01};
  // Steering: road-wheel noise, the zero offset (bias), 0.1 deg hand-wheel quantum.
  s.steering = {uniform(&r, 0.0001, 0.0005), uniform(&r, -0.004, 0.004), 0.0001, delay(0.02), 0.01};

  // The user's file: nominal values with realistic errors, no tyre shape.
  VehicleFile& n = z.nominal;
  n.name = fmt::format("zoo seed {} (nominal)", seed);
  auto& np = n.estimator.vehicle;
  np = vp;
  np.mass_kg = vp.mass_kg * uniform(&r, 0.95, 1.05);
  const double cog_shift = uniform(&r, -0.02, 0.02) * wheelbase;
  np.cog_to_front_axle_m = vp.cog_to_front_axle_m + cog_shift;
  np.cog_to_rear_axle_m = vp.cog_to_rear_axle_m - cog_shift;
  np.yaw_inertia_kgm2 = vp.yaw_inertia_kgm2 * uniform(&r, 0.8, 1.2);
  np.cornering_stiffness_front_npr = c_true[0] * uniform(&r, 0.7, 1.3);
  np.cornering_stiffness_rear_npr = c_true[1] * uniform(&r, 0.7, 1.3);
  z.nominal_mu = z.road_mu * uniform(&r, 0.85, 1.15);

  // The manoeuvre (seed mod 5), scaled to the road's mu.
  const double mug = z.road_mu * kGravity;
  ManoeuvreSpec& m = z.manoeuvre;
  switch (seed % 5U) {
    case 0: {
      m.kind = ManoeuvreKind::kCircle;
      m.speed_mps = uniform(&r, 15.0, 25.0);
      m.duration_s = 60.0;
      // Ramp steer from 0.1 to 0.9 mu g (linear estimate) over 58 s.
      m.steer_amplitude_rad = steer_for(t, 0.1 * mug, m.speed_mps);
      m.steer_ramp_radps = (steer_for(t, 0.9 * mug, m.speed_mps) - m.steer_amplitude_rad) / 58.0;
      break;
    }
    case 1:
      m.kind = ManoeuvreKind::kStepSteer;
      m.speed_mps = uniform(&r, 18.0, 28.0);
      m.steer_amplitude_rad = steer_for(t, 0.5 * mug, m.speed_mps);
      break;
    case 2:
      m.kind = ManoeuvreKind::kSineWithDwell;
      m.speed_mps = uniform(&r, 18.0, 28.0);
      m.steer_amplitude_rad = steer_for(t, 0.7 * mug, m.speed_mps);
      break;
    case 3:
      // Peak a_y of the lane-change path is about 0.0192 u^2: aim at 0.6 mu g.
      m.kind = ManoeuvreKind::kLaneChange;
      m.speed_mps = std::clamp(std::sqrt(0.6 * mug / 0.0192) * uniform(&r, 0.9, 1.0), 8.0, 22.0);
      break;
    default:
      m.kind = ManoeuvreKind::kLap;
      m.speed_mps = uniform(&r, 25.0, 35.0);
      m.lap_lateral_accel_mps2 = 0.6 * mug;
      break;
  }
  // Calibration drive: a gentle lap (0.35 mu g), another sensor-noise draw.
  z.calibration.kind = ManoeuvreKind::kLap;
  z.calibration.speed_mps = 25.0;
  z.calibration.lap_lateral_accel_mps2 = 0.35 * mug;
  z.calibration_sensor_seed = seed + 1000000U;
  return z;
}

const std::vector<std::string>& zoo_config_names() {
  // The nominal-file configurations first (all that --no-calibrate runs), in this order.
  static const std::vector<std::string> names = {"kf",
                                                 "fgls",
                                                 "nonlinear",
                                                 "blend",
                                                 "fgls_cal",
                                                 "nonlinear_cal",
                                                 "fgls_cal_inertia",
                                                 "fgls_noise",
                                                 "nonlinear_noise",
                                                 "blend_cal",
                                                 "blend_noise"};
  return names;
}

namespace {

ZooEstimatorScore score_rows(const std::vector<EstimateRow>& rows,
                             const std::vector<double>& beta_true) {
  ZooEstimatorScore s;
  double sum = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double e = rows[k].beta_rad - beta_true[k];
    sum += e * e;
    if (std::fabs(e) <= 2.0 * rows[k].beta_sigma_rad) ++s.within_2sigma;
    if (std::fabs(e) > kConfidentlyWrongRad && core::is_valid(rows[k].status)) {
      ++s.confidently_wrong;
    }
    if (core::is_valid(rows[k].status)) ++s.usable;
  }
  s.samples = rows.size();
  const double n = static_cast<double>(std::max<std::size_t>(rows.size(), 1));
  s.beta_rmse_deg = kRadToDeg * std::sqrt(sum / n);
  s.within_2sigma_pct = 100.0 * static_cast<double>(s.within_2sigma) / n;
  s.usable_pct = 100.0 * static_cast<double>(s.usable) / n;
  return s;
}

// Every configuration but the blend also gets the believed friction for its monitor's friction
// gate (the blend has its own, on the same mu).
RunOptions fgls_options(double mu) {
  RunOptions o;
  o.kind = EstimatorKind::kFixedLag;
  o.road_mu = mu;
  o.prior_mode = core::PriorMode::kMarginal;
  o.lag = 0;
  return o;
}

RunOptions kf_options(double mu) {
  RunOptions o;
  o.kind = EstimatorKind::kKalman;
  o.road_mu = mu;
  return o;
}

RunOptions nonlinear_options(double mu) {
  RunOptions o;
  o.kind = EstimatorKind::kSaturating;
  o.lag = 0;
  o.saturating.tyre_mu = mu;
  o.road_mu = mu;
  return o;
}

// The blend (core/model_blend.hpp): the Kalman filter and the saturating smoother with the
// believed friction, at lag 0.
RunOptions blend_options(double mu) {
  RunOptions o;
  o.kind = EstimatorKind::kBlend;
  o.saturating.tyre_mu = mu;
  return o;
}

}  // namespace

ZooDriveResult run_zoo_drive(std::uint64_t seed, const ZooOptions& options) {
  const ZooCase z = make_zoo_case(seed);
  ZooDriveResult res;
  res.seed = seed;
  res.manoeuvre = manoeuvre_name(z.manoeuvre.kind);
  SimulatedDrive drive;
  try {
    drive = simulate(z.truth, z.manoeuvre);
  } catch (const InputError& e) {
    res.discard_reason = "spin: simulator range left";
    return res;
  }
  for (const TruthRow& row : drive.truth) {
    res.max_abs_beta_deg = std::max(res.max_abs_beta_deg, kRadToDeg * std::fabs(row.beta_rad));
    res.max_abs_ay_mps2 = std::max(res.max_abs_ay_mps2, std::fabs(row.lateral_accel_mps2));
  }
  res.samples = drive.truth.size();
  if (res.max_abs_beta_deg > kRadToDeg * kZooSpinBetaRad) {
    res.discard_reason = fmt::format("spin: |beta| {:.1f} deg > {:.0f}", res.max_abs_beta_deg,
                                     kRadToDeg * kZooSpinBetaRad);
    return res;
  }
  res.scored = true;
  VehicleFile calibrated = z.nominal;
  VehicleFile calibrated_inertia = z.nominal;
  VehicleFile noise_fitted = z.nominal;
  SimulatedDrive cal_drive;
  if (options.calibrate) {
    VehicleFile ct = z.truth;
    ct.simulation.seed = static_cast<double>(z.calibration_sensor_seed);
    cal_drive = simulate(ct, z.calibration);
    CalibrationOptions co;
    co.road_mu = z.nominal_mu;
    co.fit_offsets = options.fit_offsets;
    co.limits.min_heldout_improvement = options.min_heldout_improvement;
    if (options.calibration_stiffness_sigma) {
      co.prior.log_stiffness_sigma = *options.calibration_stiffness_sigma;
    }
    if (options.max_rear_stiffness_raise) {
      co.limits.max_rear_stiffness_raise = *options.max_rear_stiffness_raise;
    }
    const CalibrationResult c = calibrate(z.nominal, cal_drive.measured, co);
    res.calibration_status = c.refused ? c.reason : "ok";
    if (!c.refused) calibrated = c.vehicle;
    co.fit_inertia = true;
    const CalibrationResult cj = calibrate(z.nominal, cal_drive.measured, co);
    res.inertia_fit_status = cj.refused ? cj.reason : "ok";
    if (!cj.refused) calibrated_inertia = cj.vehicle;
    CalibrationOptions no = co;
    no.fit_inertia = false;
    no.fit_noise = true;
    const CalibrationResult cn = calibrate(z.nominal, cal_drive.measured, no);
    res.noise_fit_status = cn.refused ? cn.reason : "ok";
    if (!cn.refused) noise_fitted = cn.vehicle;
  }
  const auto samples = drive.measured.samples<double>();
  const std::vector<double>& beta = drive.measured.beta_true_rad;
  auto run = [&](const VehicleFile& v, RunOptions o) {
    if (!options.friction_gate) o.road_mu.reset();
    return score_rows(run_estimator(v, samples, o), beta);
  };
  res.scores.push_back(run(z.nominal, kf_options(z.nominal_mu)));
  res.scores.push_back(run(z.nominal, fgls_options(z.nominal_mu)));
  res.scores.push_back(run(z.nominal, nonlinear_options(z.nominal_mu)));
  res.scores.push_back(run(z.nominal, blend_options(z.nominal_mu)));
  if (options.calibrate) {
    res.scores.push_back(run(calibrated, fgls_options(z.nominal_mu)));
    res.scores.push_back(run(calibrated, nonlinear_options(z.nominal_mu)));
    res.scores.push_back(run(calibrated_inertia, fgls_options(z.nominal_mu)));
    res.scores.push_back(run(noise_fitted, fgls_options(z.nominal_mu)));
    res.scores.push_back(run(noise_fitted, nonlinear_options(z.nominal_mu)));
    res.scores.push_back(run(calibrated, blend_options(z.nominal_mu)));
    res.scores.push_back(run(noise_fitted, blend_options(z.nominal_mu)));
  }
  if (!options.write_drives.empty()) {
    const std::filesystem::path dir = options.write_drives / fmt::format("{}", seed);
    write_simulated_drive(dir, drive);
    write_text_file(dir / "nominal.toml", to_toml(z.nominal));
    write_text_file(dir / "truth.toml", to_toml(z.truth));
    // The friction the user believes: --tyre-mu of the saturating smoother, --mu of calibrate.
    write_text_file(dir / "nominal_mu.txt", fmt::format("{:.17g}\n", z.nominal_mu));
    if (options.calibrate) {
      write_simulated_drive(dir / "calibration", cal_drive);
      if (res.calibration_status == "ok") {
        write_text_file(dir / "calibrated.toml", to_toml(calibrated));
      }
      if (res.noise_fit_status == "ok") {
        write_text_file(dir / "noise_fitted.toml", to_toml(noise_fitted));
      }
    }
  }
  return res;
}

namespace {

std::string csv_field(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// Linear interpolation between order statistics (numpy's default).
double percentile(std::vector<double> x, double p) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  const double pos = p / 100.0 * static_cast<double>(x.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, x.size() - 1);
  return x[i] + (pos - static_cast<double>(i)) * (x[j] - x[i]);
}

}  // namespace

std::string format_zoo_csv(const std::vector<ZooDriveResult>& rows) {
  std::string s =
      "seed,manoeuvre,scored,discard_reason,samples,max_abs_beta_deg,max_abs_ay_mps2,"
      "calibration,inertia_fit,noise_fit";
  for (const std::string& c : zoo_config_names()) {
    s += fmt::format(",{0}_rmse_deg,{0}_in2sigma_pct,{0}_wrong3deg,{0}_usable_pct", c);
  }
  s += "\n";
  for (const ZooDriveResult& r : rows) {
    s += fmt::format("{},{},{},{},{},{:.9g},{:.9g},{},{},{}", r.seed, r.manoeuvre, r.scored ? 1 : 0,
                     csv_field(r.discard_reason), r.samples, r.max_abs_beta_deg, r.max_abs_ay_mps2,
                     csv_field(r.calibration_status), csv_field(r.inertia_fit_status),
                     csv_field(r.noise_fit_status));
    for (std::size_t i = 0; i < zoo_config_names().size(); ++i) {
      if (i < r.scores.size()) {
        const ZooEstimatorScore& e = r.scores[i];
        s += fmt::format(",{:.9g},{:.9g},{},{:.9g}", e.beta_rmse_deg, e.within_2sigma_pct,
                         e.confidently_wrong, e.usable_pct);
      } else {
        s += ",,,,";
      }
    }
    s += "\n";
  }
  return s;
}

std::string format_zoo_summary(const std::vector<ZooDriveResult>& rows) {
  std::vector<const ZooDriveResult*> scored;
  std::size_t discarded = 0;
  std::size_t cal_refused = 0;
  std::size_t inertia_refused = 0;
  std::size_t noise_refused = 0;
  for (const ZooDriveResult& r : rows) {
    if (!r.scored) {
      ++discarded;
      continue;
    }
    scored.push_back(&r);
    if (!r.calibration_status.empty() && r.calibration_status != "ok") ++cal_refused;
    if (!r.inertia_fit_status.empty() && r.inertia_fit_status != "ok") ++inertia_refused;
    if (!r.noise_fit_status.empty() && r.noise_fit_status != "ok") ++noise_refused;
  }
  std::string s = fmt::format(
      "{{\n  \"drives\": {},\n  \"scored\": {},\n  \"discarded_spin\": {},\n"
      "  \"calibration_refused\": {},\n  \"inertia_fit_refused\": {},\n"
      "  \"noise_fit_refused\": {},\n  \"estimators\": {{",
      rows.size(), scored.size(), discarded, cal_refused, inertia_refused, noise_refused);
  const auto& names = zoo_config_names();
  bool first = true;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<double> rmse;
    std::size_t in2 = 0;
    std::size_t usable = 0;
    std::size_t n = 0;
    std::size_t wrong = 0;
    std::size_t wrong_drives = 0;
    std::size_t wins = 0;
    std::size_t worse10 = 0;
    double min_cov = 100.0;
    double worst = 0;
    std::uint64_t worst_seed = 0;
    for (const ZooDriveResult* r : scored) {
      if (i >= r->scores.size()) continue;
      const ZooEstimatorScore& e = r->scores[i];
      rmse.push_back(e.beta_rmse_deg);
      in2 += e.within_2sigma;
      usable += e.usable;
      n += e.samples;
      wrong += e.confidently_wrong;
      wrong_drives += e.confidently_wrong > 0 ? 1 : 0;
      min_cov = std::min(min_cov, e.within_2sigma_pct);
      if (e.beta_rmse_deg > worst) {
        worst = e.beta_rmse_deg;
        worst_seed = r->seed;
      }
      const double kf = r->scores[0].beta_rmse_deg;
      if (e.beta_rmse_deg < kf) ++wins;
      if (e.beta_rmse_deg > 1.1 * kf) ++worse10;
    }
    if (rmse.empty()) continue;
    s += fmt::format(
        "{}\n    \"{}\": {{\"drives\": {}, \"median_rmse_deg\": {:.9g}, \"p90_rmse_deg\": {:.9g}, "
        "\"worst_rmse_deg\": {:.9g}, \"worst_seed\": {}, \"within_2sigma_pct\": {:.9g}, "
        "\"min_drive_within_2sigma_pct\": {:.9g}, \"wins_vs_kf\": {}, \"worse_than_kf_10pct\": "
        "{}, \"confidently_wrong_samples\": {}, \"confidently_wrong_drives\": {}, "
        "\"usable_pct\": {:.9g}}}",
        first ? "" : ",", names[i], rmse.size(), percentile(rmse, 50), percentile(rmse, 90), worst,
        worst_seed,
        100.0 * static_cast<double>(in2) / static_cast<double>(std::max<std::size_t>(n, 1)),
        min_cov, wins, worse10, wrong, wrong_drives,
        100.0 * static_cast<double>(usable) / static_cast<double>(std::max<std::size_t>(n, 1)));
    first = false;
  }
  s += "\n  }";
  // Calibration effect per estimator: per drive, calibrated / nominal.
  if (!scored.empty() && scored.front()->scores.size() == names.size()) {
    constexpr std::size_t kPairs = 6;
    const char* pairs[kPairs][2] = {{"fgls_cal", "fgls"},   {"fgls_cal_inertia", "fgls"},
                                    {"fgls_noise", "fgls"}, {"nonlinear_cal", "nonlinear"},
                                    {"blend_cal", "blend"}, {"blend_noise", "blend"}};
    const auto index_of = [&names](const char* name) {
      return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    };
    s += ",\n  \"calibration_effect\": {";
    for (std::size_t p = 0; p < kPairs; ++p) {
      const std::size_t idx[2] = {index_of(pairs[p][0]), index_of(pairs[p][1])};
      std::vector<double> ratio;
      std::vector<double> base;
      std::vector<double> after;
      std::size_t worse10 = 0;
      std::size_t better = 0;
      double worst_ratio = 0;
      for (const ZooDriveResult* r : scored) {
        const double a = r->scores[idx[0]].beta_rmse_deg;
        const double b = r->scores[idx[1]].beta_rmse_deg;
        ratio.push_back(a / b);
        base.push_back(b);
        after.push_back(a);
        if (a > 1.1 * b) ++worse10;
        if (a < b) ++better;
        worst_ratio = std::max(worst_ratio, a / b);
      }
      s += fmt::format(
          "{}\n    \"{}_vs_{}\": {{\"median_rmse_deg_before\": {:.9g}, \"median_rmse_deg_after\": "
          "{:.9g}, \"median_ratio\": {:.9g}, \"worst_ratio\": {:.9g}, \"drives_better\": {}, "
          "\"drives_worse_10pct\": {}}}",
          p == 0 ? "" : ",", pairs[p][0], pairs[p][1], percentile(base, 50), percentile(after, 50),
          percentile(ratio, 50), worst_ratio, better, worse10);
    }
    s += "\n  }";
  }
  s += "\n}\n";
  return s;
}

}  // namespace sideslip::host
