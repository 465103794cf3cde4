// sideslip convert: a Stanford-layout text drive -> a candump log via the DBC.
#include <cstdio>
#include <memory>
#include <string>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct ConvertArgs {
  std::string dataset;
  std::string dbc;
  std::string vehicle;
  std::string output;
  host::ConvertOptions options;
};

void run(const ConvertArgs& a) {
  host::check_dbc_matches_build(a.dbc);
  const host::VehicleFile vehicle = host::load_vehicle_file(a.vehicle);
  const host::Dataset data = host::load_dataset(a.dataset);
  const auto frames = host::convert_to_frames(data, vehicle, a.options);
  const std::string tmp = a.output + ".tmp";
  canlog::write_candump_file(tmp, frames);
  if (std::rename(tmp.c_str(), a.output.c_str()) != 0) {
    throw host::InputError(a.output + ":0: cannot rename the written log into place");
  }
  std::printf("convert: %zu samples -> %zu frames -> %s\n", data.size(), frames.size(),
              a.output.c_str());
}
}  // namespace

void register_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "Turn a text drive into a candump CAN log");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--dbc", args->dbc, "the bus DBC (must match this build's codec)")->required();
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML (steering ratio, sample period)")
      ->required();
  cmd->add_option("--output", args->output, "candump log to write")->required();
  cmd->add_option("--interface", args->options.interface_name, "interface name in the log");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
