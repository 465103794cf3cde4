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
  auto dump = std::make_shared<bool>(false);
  cmd->add_option("file", *file, "DBC file")->required();
  cmd->add_flag("--json", *json, "Print JSON (warnings listed under \"warnings\")");
  cmd->add_flag("--dump", *dump,
                "Print the canonical structure dump (messages, IDs, DLC, signal layout, scaling, "
                "multiplexing) that tests/dbc/corpus compares with canmatrix")
      ->excludes("--json");
  cmd->callback([file, json, dump]() {
    std::string out;
    std::string err;
    using sideslip::dbc::DumpMode;
    const DumpMode mode =
        *json ? DumpMode::kJson : (*dump ? DumpMode::kStructure : DumpMode::kText);
    const int code = sideslip::dbc::run_dbc_dump(*file, mode, &out, &err);
    std::fwrite(out.data(), 1, out.size(), stdout);
    std::fwrite(err.data(), 1, err.size(), stderr);
    std::fflush(stdout);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace sideslip::cli
