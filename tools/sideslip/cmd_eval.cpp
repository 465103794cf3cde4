// sideslip eval: the RMSE table of every estimator on a drive with beta_true.
#include <cstdio>
#include <memory>
#include <optional>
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
struct EvalArgs {
  std::string dataset;
  std::string vehicle;
  std::string json;
  std::size_t window = 5;
  std::optional<double> offset_walk;
  bool ay_offset = false;
  bool nonlinear = false;
  bool adaptive = false;
  SaturatingOverrides saturating;
  NoiseOverrides noise;
};

std::vector<host::RunOptions> standard_runs(const EvalArgs& a, const host::VehicleFile& sat) {
  const std::size_t window = a.window;
  const std::optional<double> offset_walk = a.offset_walk;
  std::vector<host::RunOptions> runs;
  host::RunOptions kf;
  kf.kind = host::EstimatorKind::kKalman;
  runs.push_back(kf);
  host::RunOptions paper;
  paper.window = window;
  runs.push_back(paper);
  host::RunOptions m0;
  m0.prior_mode = core::PriorMode::kMarginal;
  m0.window = window;
  m0.lag = 0;
  runs.push_back(m0);
  host::RunOptions mw = m0;
  mw.lag = window - 1;
  runs.push_back(mw);
  host::RunOptions batch;
  batch.kind = host::EstimatorKind::kBatch;
  runs.push_back(batch);
  if (offset_walk || a.ay_offset) {
    host::RunOptions o0 = m0;
    o0.ay_offset = true;
    o0.offset_walk_mps2 = offset_walk;
    runs.push_back(o0);
    o0.lag = window - 1;
    runs.push_back(o0);
  }
  for (const bool adapt : {false, true}) {
    if (!(adapt ? a.adaptive : a.nonlinear)) continue;
    runs.push_back(saturating_run(sat, a.saturating, adapt, 0, window));
    runs.push_back(saturating_run(sat, a.saturating, adapt, window - 1, window));
  }
  return runs;
}

void run(const EvalArgs& a) {
  std::vector<host::NamedPath> inputs = host::dataset_inputs("--dataset", a.dataset);
  inputs.emplace_back("--vehicle", a.vehicle);
  host::refuse_output_clashes({{"--json", a.json}}, inputs);
  check_saturating_options_used(a.saturating, a.nonlinear || a.adaptive, a.adaptive,
                                "--nonlinear or --adaptive", "--adaptive");
  const RunVehicles vehicles = load_run_vehicles(a.vehicle, a.noise);
  const host::Dataset data = host::load_dataset(a.dataset);
  host::check_sample_period(data, vehicles.linear.estimator.sample_period_s, a.dataset);
  if (!data.has_beta_true()) {
    throw host::InputError(
        fmt::format("{}/beta_true.txt:0: eval needs the measured sideslip", a.dataset));
  }
  const auto samples = data.samples<double>();
  const auto spans = host::evaluation_spans(data.size());
  std::vector<host::Scores> all;
  for (const host::RunOptions& opt : standard_runs(a, vehicles.saturating)) {
    const host::VehicleFile& v = vehicles.for_run(opt);
    const auto rows = host::run_estimator(v, samples, opt);
    // Named with what the file adds (an armed friction gate), as `estimate` names its run.
    all.push_back(host::score(host::describe(host::with_file_settings(v, opt)), rows,
                              data.beta_true_rad, data.yaw_rate_radps));
  }
  std::printf("%zu samples; halves: first [0, %zu), held-out second [%zu, %zu)\n", data.size(),
              spans[0].end, spans[1].begin, spans[1].end);
  std::printf("%-44s %28s   %28s\n", "", "beta RMSE (deg)", "yaw-rate RMSE (deg/s)");
  std::printf("%-44s %9s %9s %9s   %9s %9s %9s\n", "estimator", "first", "second", "whole", "first",
              "second", "whole");
  for (const host::Scores& s : all) {
    const auto& n = s.span_samples;
    std::printf("%-44s %9s %9s %9s   %9s %9s %9s\n", s.estimator.c_str(),
                host::table_figure(s.beta_rmse_deg[0], n[0]).c_str(),
                host::table_figure(s.beta_rmse_deg[1], n[1]).c_str(),
                host::table_figure(s.beta_rmse_deg[2], n[2]).c_str(),
                host::table_figure(s.yaw_rate_rmse_dps[0], n[0]).c_str(),
                host::table_figure(s.yaw_rate_rmse_dps[1], n[1]).c_str(),
                host::table_figure(s.yaw_rate_rmse_dps[2], n[2]).c_str());
  }
  if (!a.json.empty()) {
    std::string j = "{\n  \"samples\": " + std::to_string(data.size()) + ",\n  \"estimators\": [\n";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const host::Scores& s = all[i];
      const auto& n = s.span_samples;
      j += fmt::format(
          "    {{\"name\": \"{}\", \"beta_rmse_deg\": {{\"first_half\": {}, \"second_half\": "
          "{}, \"whole\": {}}}, \"yaw_rate_rmse_dps\": {{\"first_half\": {}, "
          "\"second_half\": {}, \"whole\": {}}}}}{}\n",
          s.estimator, host::json_figure(s.beta_rmse_deg[0], n[0]),
          host::json_figure(s.beta_rmse_deg[1], n[1]), host::json_figure(s.beta_rmse_deg[2], n[2]),
          host::json_figure(s.yaw_rate_rmse_dps[0], n[0]),
          host::json_figure(s.yaw_rate_rmse_dps[1], n[1]),
          host::json_figure(s.yaw_rate_rmse_dps[2], n[2]), i + 1 < all.size() ? "," : "");
    }
    j += "  ]\n}\n";
    host::write_text_file(a.json, j);
  }
}
}  // namespace

void register_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "RMSE of every estimator on a drive with beta_true");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file")->required();
  cmd->add_option("--json", args->json, "also write the table as JSON");
  cmd->add_option("--window", args->window, "fixed-lag window length M (1..20)")
      ->check(host::decimal_count());
  cmd->add_flag("--ay-offset", args->ay_offset,
                "also run the 3-state a_y-offset smoother (settings: the vehicle's [ay_offset])");
  cmd->add_option("--ay-offset-walk", args->offset_walk,
                  "also run the 3-state smoother with this a_y offset random walk (m/s^2; "
                  "overrides [ay_offset] offset_walk_mps2)");
  cmd->add_flag("--nonlinear", args->nonlinear,
                "also run the saturating-tyre Gauss-Newton smoother (lag 0 and M-1)");
  cmd->add_flag("--adaptive", args->adaptive,
                "also run it with online cornering-stiffness adaptation (lag 0 and M-1)");
  add_noise_overrides(cmd, &args->noise);
  add_saturating_options(cmd, &args->saturating);
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
