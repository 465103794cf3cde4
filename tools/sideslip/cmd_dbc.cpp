// sideslip dbc: print what the DBC parser understood (the `cantools dump` of this project).
#include <cstdio>
#include <memory>
#include <string>

#include "dbc/dbc_format.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

void register_dbc_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "dbc", "Print every message and signal of a DBC file as parsed (like `cantools dump`)");
  // Shared with the callback, which runs after parsing when the options are filled in.
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("file", *file, "DBC file")->required();
  cmd->add_flag("--json", *json, "Print JSON instead of text");
  cmd->callback([file, json]() {
    std::string out;
    std::string err;
    const int code = sideslip::dbc::run_dbc_dump(*file, *json, &out, &err);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fwrite(err.data(), 1, err.size(), stderr);
    std::fflush(stdout);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace sideslip::cli
