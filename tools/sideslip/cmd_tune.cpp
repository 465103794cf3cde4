// sideslip tune: factor-noise sigmas by minimising the beta RMSE of the
// `marginal` fixed-lag smoother at one lag on the FIRST rows of a drive with
// beta_true (the tuning protocol). The rows after the fit range are cut off
// before anything runs, so they cannot influence the result.
//
// --saturating nonlinear|adaptive --train DIR...: the saturating-tyre smoother's [nonlinear]
// settings on TRAINING drives only (other drives than the scored ones, e.g. the seed-2
// simulations of scripts/demo): coordinate search in log sigma (factors 2, sqrt 2, 2^(1/4)) over
// its four factor sigmas and the two model-mismatch terms, and in additive steps (0.02, 0.01,
// 0.005) over the a_y gain, minimising sum over drives of log(beta RMSE) + 4 (log mean NEES)^2 +
// 5 per percentage point of 2-sigma coverage outside [91, 97] %. Writes the vehicle file with
// the chosen [nonlinear] table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "host/cli_count.hpp"
#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/output_file.hpp"
#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct TuneArgs {
  std::string dataset;
  std::string vehicle;
  std::string output;
  std::size_t window = 5;
  std::size_t lag = 0;
  std::optional<std::size_t> fit_rows;
  std::string saturating;          // "", "nonlinear" or "adaptive"
  std::vector<std::string> train;  // --saturating: the training drives
};

// ---- --saturating: the [nonlinear] settings on training drives --------------------------------
struct DriveScore {
  double rmse_deg{0}, within2_pct{0}, nees{0};
};

DriveScore score_drive(const std::vector<host::EstimateRow>& rows, const host::Dataset& d) {
  double se = 0.0;
  double nees = 0.0;
  std::size_t in2 = 0;
  std::size_t with_sigma = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double e = rows[k].beta_rad - d.beta_true_rad[k];
    se += e * e;
    const double s = rows[k].beta_sigma_rad;
    if (s > 0.0) {
      ++with_sigma;
      in2 += std::fabs(e) <= 2.0 * s ? 1U : 0U;
      nees += (e / s) * (e / s);
    }
  }
  DriveScore r;
  r.rmse_deg = 57.29577951308232 * std::sqrt(se / static_cast<double>(rows.size()));
  r.within2_pct =
      with_sigma > 0 ? 100.0 * static_cast<double>(in2) / static_cast<double>(with_sigma) : 0.0;
  r.nees = with_sigma > 0 ? nees / static_cast<double>(with_sigma) : 0.0;
  return r;
}

// One searched setting: where it lives in [nonlinear] and how it steps.
struct Axis {
  const char* key;
  double& (*field)(host::VehicleFile&);
  bool additive;  // steps 0.02 / 2^level instead of factors
};

// Settings are used as 6 significant digits (what the written file keeps readable).
double round6(double x) {
  return std::stod(fmt::format("{:.6g}", x));
}

// Rows [0, rows) of d at or above the speed below which no estimator fuses its model: a fit on
// fewer than 100 of them has nothing to fit (a drive with every speed 0 or negative "tuned" to
// the start values, a one-row drive to a yaw-rate sigma of 4e-7).
void require_moving_rows(const host::Dataset& d, std::size_t rows, const host::VehicleFile& v,
                         const std::string& dir, const char* what) {
  const double min_speed = v.estimator.limits.min_speed_mps;
  std::size_t moving = 0;
  for (std::size_t k = 0; k < rows && k < d.size(); ++k) {
    moving += d.speed_mps[k] >= min_speed ? 1U : 0U;
  }
  if (moving < 100) {
    throw host::InputError(
        fmt::format("{}: {} holds {} samples at or above [limits] min_speed_mps ({:g} m/s); tune "
                    "fits on at least 100",
                    dir, what, moving, min_speed));
  }
}

void run_saturating(const TuneArgs& a) {
  if (a.train.empty()) throw host::InputError("option --train: at least one training drive");
  host::VehicleFile v = host::load_vehicle_file(a.vehicle);
  if (!v.has_tyre) {
    // Named here: the smoother's own message suggests --tyre-mu, which tune does not take.
    throw host::InputError(fmt::format(
        "{}:0: missing table [tyre]: tune --saturating needs the friction coefficient its "
        "smoother saturates at (see vehicles/demo_sedan.toml)",
        a.vehicle));
  }
  std::vector<host::Dataset> drives;
  for (const std::string& dir : a.train) {
    drives.push_back(host::load_dataset(dir));
    host::check_sample_period(drives.back(), v.estimator.sample_period_s, dir);
    if (!drives.back().has_beta_true()) {
      throw host::InputError(fmt::format("{}/beta_true.txt:0: tune needs the reference", dir));
    }
    require_moving_rows(drives.back(), drives.back().size(), v, dir, "the training drive");
  }
  const bool adapt = a.saturating == "adaptive";
  // Start: the ESC cluster's sensor noise plus margin (demo sedan [sensors]).
  host::NonlinearSettings& n = v.nonlinear;
  v.has_nonlinear = true;
  n.noise.beta_dynamics_rad = 1e-4;
  n.noise.yaw_rate_dynamics_radps = 1e-3;
  n.noise.yaw_rate_meas_radps = 4.5e-3;
  n.noise.lateral_accel_mps2 = 0.1;
  n.force_error_fraction = 0.05;
  n.force_error_quadratic = 0.05;
  n.lateral_accel_gain = 1.05;
  using F = host::VehicleFile;
  const Axis axes[] = {
      {"beta_dynamics_rad", [](F& f) -> double& { return f.nonlinear.noise.beta_dynamics_rad; },
       false},
      {"yaw_rate_dynamics_radps",
       [](F& f) -> double& { return f.nonlinear.noise.yaw_rate_dynamics_radps; }, false},
      {"yaw_rate_meas_radps", [](F& f) -> double& { return f.nonlinear.noise.yaw_rate_meas_radps; },
       false},
      {"lateral_accel_mps2", [](F& f) -> double& { return f.nonlinear.noise.lateral_accel_mps2; },
       false},
      {"force_error_fraction", [](F& f) -> double& { return f.nonlinear.force_error_fraction; },
       false},
      {"force_error_quadratic", [](F& f) -> double& { return f.nonlinear.force_error_quadratic; },
       false},
      {"lateral_accel_gain", [](F& f) -> double& { return f.nonlinear.lateral_accel_gain; }, true}};
  std::vector<DriveScore> last;
  auto cost = [&](const host::VehicleFile& cand, std::vector<DriveScore>* scores) {
    host::VehicleFile r = cand;
    for (const Axis& ax : axes) ax.field(r) = round6(ax.field(r));
    host::RunOptions opt = host::saturating_run(r, adapt, a.lag, a.window);
    // The NEES / coverage objective is of the model's own sigma (the [nonlinear] noise is what
    // is tuned): the monitor's model band, sized for a file's parameter error, is off here.
    opt.model_sigma_base_rad = 0.0;
    opt.model_sigma_rear_slip_fraction = 0.0;
    host::VehicleFile sat = host::saturating_vehicle(r);
    sat.road_mu.reset();  // and so is the friction gate's sigma floor (a file's [monitor] road_mu)
    double j = 0.0;
    scores->clear();
    for (const host::Dataset& d : drives) {
      const DriveScore s = score_drive(host::run_estimator(sat, d.samples<double>(), opt), d);
      scores->push_back(s);
      const double log_nees = std::log(std::max(s.nees, 1e-9));
      j += std::log(s.rmse_deg) + 4.0 * log_nees * log_nees +
           5.0 * std::max({0.0, 91.0 - s.within2_pct, s.within2_pct - 97.0});
    }
    return j;
  };
  double best = cost(v, &last);
  int evals = 1;
  std::printf("tune --saturating %s: %zu training drives, lag %zu; start cost %.4f\n",
              a.saturating.c_str(), drives.size(), a.lag, best);
  const double steps[] = {2.0, std::sqrt(2.0), std::pow(2.0, 0.25)};
  for (int level = 0; level < 3; ++level) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (const Axis& ax : axes) {
        for (const double f : {steps[level], 1.0 / steps[level]}) {
          double& x = ax.field(v);
          const double old = x;
          x = ax.additive ? old + (0.02 / std::pow(2.0, level)) * (f > 1.0 ? 1.0 : -1.0) : old * f;
          std::vector<DriveScore> scores;
          const double j = cost(v, &scores);
          ++evals;
          if (j < best - 1e-9) {
            best = j;
            last = scores;
            improved = true;
          } else {
            x = old;
          }
        }
      }
    }
  }
  for (const Axis& ax : axes) ax.field(v) = round6(ax.field(v));
  std::printf("  %d evaluations, cost %.4f; chosen:", evals, best);
  for (const Axis& ax : axes) std::printf(" %s %.6g", ax.key, ax.field(v));
  std::printf("\n");
  for (std::size_t i = 0; i < drives.size(); ++i) {
    std::printf("  %-40s beta RMSE %.4f deg  in2s %5.1f %%  NEES %.2f\n", a.train[i].c_str(),
                last[i].rmse_deg, last[i].within2_pct, last[i].nees);
  }
  host::write_text_file(a.output, host::to_toml(v));
  std::printf("  -> %s\n", a.output.c_str());
}

// Every drive and the start file are inputs; the tuned file is written elsewhere.
void refuse_output_clashes(const TuneArgs& a) {
  std::vector<host::NamedPath> inputs = {{"--vehicle", a.vehicle}};
  if (!a.dataset.empty()) {
    for (auto& in : host::dataset_inputs("--dataset", a.dataset)) inputs.push_back(std::move(in));
  }
  for (const std::string& d : a.train) {
    for (auto& in : host::dataset_inputs("--train", d)) inputs.push_back(std::move(in));
  }
  host::refuse_output_clashes({{"--output", a.output}}, inputs);
}

void run(const TuneArgs& a) {
  // Each mode reads its own drives: the other's options did nothing (the file was the same).
  if (!a.saturating.empty() && (!a.dataset.empty() || a.fit_rows)) {
    throw host::InputError(
        fmt::format("option {}: with --saturating, tune runs on the --train drives (whole)",
                    !a.dataset.empty() ? "--dataset" : "--fit-rows"));
  }
  if (a.saturating.empty() && !a.train.empty()) {
    throw host::InputError(
        "option --train: only with --saturating (the noise tune fits --dataset)");
  }
  refuse_output_clashes(a);
  if (!a.saturating.empty()) {
    run_saturating(a);
    return;
  }
  if (a.dataset.empty()) throw host::InputError("option --dataset: required (or --saturating)");
  host::VehicleFile v = host::load_vehicle_file(a.vehicle);
  host::Dataset d = host::load_dataset(a.dataset);
  host::check_sample_period(d, v.estimator.sample_period_s, a.dataset);
  if (!d.has_beta_true()) {
    throw host::InputError(fmt::format("{}/beta_true.txt:0: tune needs the reference", a.dataset));
  }
  const std::size_t rows = a.fit_rows.value_or(d.size() / 2);
  if (a.fit_rows && (rows < 100 || rows > d.size())) {
    throw host::InputError(fmt::format("option --fit-rows: {} is outside 100..{}", rows, d.size()));
  }
  if (rows < 100) {  // the default first half: blame the drive, not an option never given
    throw host::InputError(
        fmt::format("{}: the first half of the drive's {} rows is {} rows; tune fits on at least "
                    "100 (a longer drive, or --fit-rows)",
                    a.dataset, d.size(), rows));
  }
  require_moving_rows(d, rows, v, a.dataset, fmt::format("rows [0, {})", rows).c_str());
  for (auto* col : {&d.t_s, &d.speed_mps, &d.lateral_accel_mps2, &d.yaw_rate_radps,
                    &d.steering_angle_rad, &d.beta_true_rad}) {
    col->resize(rows);
  }
  const auto samples = d.samples<double>();
  host::RunOptions opt;
  opt.prior_mode = core::PriorMode::kMarginal;
  opt.window = a.window;
  opt.lag = a.lag;
  auto cost = [&](const host::VehicleFile& cand) {
    const auto est = host::run_estimator(cand, samples, opt);
    std::vector<double> beta(est.size());
    for (std::size_t k = 0; k < est.size(); ++k) beta[k] = est[k].beta_rad;
    return 57.29577951308232 * host::rms_error(beta, d.beta_true_rad, 0, rows);
  };
  double best = cost(v);
  std::printf("tune: fitting on rows [0, %zu) only; marginal M=%zu lag=%zu; start %.4f deg\n", rows,
              a.window, a.lag, best);
  // Coordinate search in log sigma: factors 2, then sqrt(2), then 2^(1/4).
  double* sig[] = {&v.estimator.noise.beta_dynamics_rad, &v.estimator.noise.yaw_rate_dynamics_radps,
                   &v.estimator.noise.yaw_rate_meas_radps, &v.estimator.noise.lateral_accel_mps2};
  const char* names[] = {"beta_dynamics_rad", "yaw_rate_dynamics_radps", "yaw_rate_meas_radps",
                         "lateral_accel_mps2"};
  int evals = 1;
  for (double f : {2.0, std::sqrt(2.0), std::pow(2.0, 0.25)}) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (std::size_t i = 0; i < 4; ++i) {
        for (double m : {f, 1.0 / f}) {
          host::VehicleFile cand = v;
          double* s = &cand.estimator.noise.beta_dynamics_rad;
          if (i == 1) s = &cand.estimator.noise.yaw_rate_dynamics_radps;
          if (i == 2) s = &cand.estimator.noise.yaw_rate_meas_radps;
          if (i == 3) s = &cand.estimator.noise.lateral_accel_mps2;
          *s *= m;
          const double c = cost(cand);
          ++evals;
          if (c < best - 1e-6) {
            best = c;
            *sig[i] = *s;
            improved = true;
          }
        }
      }
    }
  }
  std::printf("  %d evaluations, first-half RMSE %.4f deg:", evals, best);
  for (std::size_t i = 0; i < 4; ++i) std::printf(" %s %.4g", names[i], *sig[i]);
  std::printf("\n");
  v.name += fmt::format(" (noise tuned, marginal lag {})", a.lag);
  host::write_text_file(a.output, host::to_toml(v));
  std::printf("  -> %s\n", a.output.c_str());
}
}  // namespace

void register_tune_command(CLI::App& app) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Factor-noise sigmas minimising the first-half beta RMSE (needs beta_true)");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file (start values)")->required();
  cmd->add_option("--output", args->output, "vehicle TOML file to write")->required();
  cmd->add_option("--window", args->window, "fixed-lag window length M (1..20)")
      ->check(host::decimal_count());
  cmd->add_option("--lag", args->lag, "lag whose RMSE is minimised (default 0)")
      ->check(host::decimal_count());
  cmd->add_option("--fit-rows", args->fit_rows, "fit on rows [0, N) (default: first half, n/2)")
      ->check(host::decimal_count());
  cmd->add_option("--saturating", args->saturating,
                  "tune the saturating smoother's [nonlinear] settings instead (nonlinear | "
                  "adaptive) on the --train drives")
      ->check(CLI::IsMember({"nonlinear", "adaptive"}));
  cmd->add_option("--train", args->train,
                  "with --saturating: training drives (folders with beta_true), repeatable");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
