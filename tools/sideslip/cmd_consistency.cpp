// sideslip consistency: is the reported 1 sigma of beta honest? Share of
// samples with |beta - beta_true| within 1 and 2 sigma, and the mean NEES.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "host/cli_count.hpp"
#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/output_file.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct ConsistencyArgs {
  std::string dataset;
  std::string vehicle;
  std::size_t window = 5;
  double sigma_scale = 1.0;
  bool fit_scale = false;
  std::string json;
  bool nonlinear = false;
  bool adaptive = false;
  SaturatingOverrides saturating;
  NoiseOverrides noise;
};

struct Coverage {
  double within1{0}, within2{0}, nees{0};
  std::size_t samples{0};  // with an estimate and a sigma: what the figures are over
};

// A figure for the JSON: null where the span had no sample to score (JSON has no NaN or inf).
std::string json_number(double v, const Coverage& c) {
  return c.samples > 0 && std::isfinite(v) ? fmt::format("{:.10g}", v) : "null";
}

Coverage coverage(const std::vector<host::EstimateRow>& rows, const std::vector<double>& truth,
                  std::size_t b, std::size_t e, double scale) {
  Coverage c;
  std::size_t n = 0;
  for (std::size_t k = b; k < e; ++k) {
    const double s = scale * rows[k].beta_sigma_rad;
    if (!(s > 0.0)) continue;  // low speed / not an estimate with a covariance
    const double z = (rows[k].beta_rad - truth[k]) / s;
    c.within1 += std::fabs(z) <= 1.0 ? 1.0 : 0.0;
    c.within2 += std::fabs(z) <= 2.0 ? 1.0 : 0.0;
    c.nees += z * z;
    ++n;
  }
  c.samples = n;
  if (n > 0) {
    c.within1 *= 100.0 / static_cast<double>(n);
    c.within2 *= 100.0 / static_cast<double>(n);
    c.nees /= static_cast<double>(n);
  }
  return c;
}

void run(const ConsistencyArgs& a) {
  check_saturating_options_used(a.saturating, a.nonlinear || a.adaptive, a.adaptive,
                                "--nonlinear or --adaptive", "--adaptive");
  const RunVehicles vehicles = load_run_vehicles(a.vehicle, a.noise);
  const host::Dataset data = host::load_dataset(a.dataset);
  host::check_sample_period(data, vehicles.linear.estimator.sample_period_s, a.dataset);
  if (!data.has_beta_true()) {
    throw host::InputError(
        fmt::format("{}/beta_true.txt:0: consistency needs the reference sideslip", a.dataset));
  }
  // Bounded so that NEES stays finite: 1e-300 made it inf, which no JSON can hold.
  if (!(a.sigma_scale >= 1e-6 && a.sigma_scale <= 1e6)) {
    throw host::InputError(
        fmt::format("option --sigma-scale: {} must be in [1e-6, 1e6]", a.sigma_scale));
  }
  host::refuse_output_clashes({{"--json", a.json}}, [&] {
    auto in = host::dataset_inputs("--dataset", a.dataset);
    in.emplace_back("--vehicle", a.vehicle);
    return in;
  }());
  if (vehicles.linear.road_mu) {
    // The file arms every run's friction gate: its floor is in the sigma scored here.
    std::printf("friction gate armed: the vehicle file's [monitor] road_mu = %g\n",
                *vehicles.linear.road_mu);
  }
  const auto spans = host::evaluation_spans(data.size());
  std::vector<std::pair<std::string, host::RunOptions>> runs;
  host::RunOptions m0;
  m0.prior_mode = core::PriorMode::kMarginal;
  m0.window = a.window;
  m0.lag = 0;
  runs.emplace_back(fmt::format("fgls-marginal lag 0"), m0);
  host::RunOptions mw = m0;
  mw.lag = a.window - 1;
  runs.emplace_back(fmt::format("fgls-marginal lag {}", a.window - 1), mw);
  host::RunOptions batch;
  batch.kind = host::EstimatorKind::kBatch;
  runs.emplace_back("batch", batch);
  for (const bool adapt : {false, true}) {
    if (!(adapt ? a.adaptive : a.nonlinear)) continue;
    const char* name = adapt ? "adaptive" : "nonlinear";
    runs.emplace_back(fmt::format("{} lag 0", name),
                      saturating_run(vehicles.saturating, a.saturating, adapt, 0, a.window));
    runs.emplace_back(
        fmt::format("{} lag {}", name, a.window - 1),
        saturating_run(vehicles.saturating, a.saturating, adapt, a.window - 1, a.window));
  }
  // The table is printed once every run has been scored: a refusal leaves no half table.
  std::string table = fmt::format("{:<22} {:>6} | {:<30} | {:<30} | {:<30}\n", "", "", "first half",
                                  "held-out second half", "whole");
  table += fmt::format("{:<22} {:>6} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9} | {:>9} {:>9} {:>9}\n",
                       "estimator", "scale", "in1s_%", "in2s_%", "NEES", "in1s_%", "in2s_%", "NEES",
                       "in1s_%", "in2s_%", "NEES");
  std::string j = "{\n  \"estimators\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto rows = host::run_estimator(vehicles.for_run(runs[i].second), data.samples<double>(),
                                          runs[i].second);
    const Coverage whole = coverage(rows, data.beta_true_rad, 0, data.size(), 1.0);
    if (whole.samples == 0) {
      throw host::InputError(
          fmt::format("{}: {} has no sample with an estimate and a sigma (every speed below "
                      "[limits] min_speed_mps?): nothing to score",
                      a.dataset, runs[i].first));
    }
    double scale = a.sigma_scale;
    if (a.fit_scale) {
      // Inflation fitted on the first half only: mean NEES there becomes 1.
      const Coverage first = coverage(rows, data.beta_true_rad, spans[0].begin, spans[0].end, 1.0);
      if (first.samples == 0 || !(first.nees > 0.0) || !std::isfinite(first.nees)) {
        throw host::InputError(fmt::format(
            "option --fit-scale: {} has no first-half sample to fit the scale on", runs[i].first));
      }
      scale = std::sqrt(first.nees);
    }
    table += fmt::format("{:<22} {:6.2f}", runs[i].first, scale);
    j += fmt::format("    {{\"name\": \"{}\", \"sigma_scale\": {:.10g}", runs[i].first, scale);
    for (const host::Span& sp : spans) {
      const Coverage c = coverage(rows, data.beta_true_rad, sp.begin, sp.end, scale);
      if (c.samples > 0) {
        table += fmt::format(" | {:9.1f} {:9.1f} {:9.2f}", c.within1, c.within2, c.nees);
      } else {
        table += fmt::format(" | {:>9} {:>9} {:>9}", "n/a", "n/a", "n/a");  // no figure, not 0
      }
      j += fmt::format(
          ", \"{}\": {{\"within_1sigma_pct\": {}, \"within_2sigma_pct\": {}, "
          "\"mean_nees\": {}}}",
          sp.name, json_number(c.within1, c), json_number(c.within2, c), json_number(c.nees, c));
    }
    table += "\n";
    j += i + 1 < runs.size() ? "},\n" : "}\n";
  }
  j += "  ]\n}\n";
  std::fputs(table.c_str(), stdout);
  std::printf("(a consistent 1 sigma: 68.3 %% within 1 sigma, 95.4 %% within 2 sigma, NEES 1)\n");
  if (!a.json.empty()) host::write_text_file(a.json, j);
}
}  // namespace

void register_consistency_command(CLI::App& app) {
  auto args = std::make_shared<ConsistencyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "consistency", "Coverage of the 1/2 sigma band of beta and the mean NEES (needs beta_true)");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file")->required();
  cmd->add_option("--window", args->window, "fixed-lag window length M (1..20)")
      ->check(host::decimal_count());
  CLI::Option* sigma_scale =
      cmd->add_option("--sigma-scale", args->sigma_scale, "multiply every sigma by this factor");
  // --fit-scale chooses the factor itself: a --sigma-scale beside it did nothing.
  cmd->add_flag("--fit-scale", args->fit_scale,
                "fit the sigma scale on the first half (mean NEES = 1 there)")
      ->excludes(sigma_scale);
  cmd->add_option("--json", args->json, "also write the table as JSON");
  cmd->add_flag("--nonlinear", args->nonlinear,
                "also the saturating-tyre Gauss-Newton smoother (lag 0 and M-1)");
  cmd->add_flag("--adaptive", args->adaptive,
                "also it with online cornering-stiffness adaptation (lag 0 and M-1)");
  add_noise_overrides(cmd, &args->noise);
  add_saturating_options(cmd, &args->saturating);
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
