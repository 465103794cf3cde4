// sideslip dbc: print what the DBC parser understood (the `cantools dump` of this project).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "dbc/dbc_format.hpp"
#include "host/car_layout_header.hpp"
#include "host/errors.hpp"
#include "host/input_map.hpp"
#include "host/output_file.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

void register_dbc_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "dbc",
      "Print every message and signal of a DBC file as parsed (like `cantools dump`), or emit "
      "the firmware car layout of an input map onto it");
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
  auto inputs = std::make_shared<std::string>();
  auto emit = std::make_shared<std::string>();
  auto name = std::make_shared<std::string>();
  CLI::Option* inputs_opt = cmd->add_option(
      "--inputs", *inputs,
      "Input map onto this DBC's signals (docs/input-map.md); with --emit-car-layout");
  cmd->add_option("--emit-car-layout", *emit,
                  "Write the map's firmware car layout header (sideslip/car/car_layout.hpp) here "
                  "instead of printing the DBC; needs --inputs")
      ->needs("--inputs")
      ->excludes("--json")
      ->excludes("--dump");
  CLI::Option* name_opt =
      cmd->add_option("--layout-name", *name,
                      "kLayoutName of the emitted header (default: the map's file name without "
                      ".toml)")
          ->needs("--emit-car-layout");
  inputs_opt->needs("--emit-car-layout");
  cmd->callback([file, json, dump, inputs, emit, name, name_opt]() {
    if (!emit->empty()) {
      host::refuse_output_clashes({{"--emit-car-layout", *emit}},
                                  {{"DBC", *file}, {"--inputs", *inputs}});
      const host::InputMap map = host::load_input_map(*inputs, *file);
      const std::string layout_name =
          name_opt->count() == 0 ? std::filesystem::path(*inputs).stem().string() : *name;
      // kLayoutName is a C++ string literal in the header.
      if (layout_name.empty() ||
          layout_name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789_-.") != std::string::npos) {
        throw host::InputError("option --layout-name: '" + layout_name +
                               "' must be letters, digits, '_', '-' or '.'");
      }
      const std::string text = host::car_layout_header(map, layout_name);
      {
        // Unchanged content is not rewritten: a relinked CLI does not recompile the firmware.
        std::ifstream old(*emit, std::ios::binary);
        const std::string current((std::istreambuf_iterator<char>(old)),
                                  std::istreambuf_iterator<char>());
        if (old && current == text) return;
      }
      // Written beside the target, then renamed: a build never sees half a header.
      host::write_text_file(*emit, text);
      return;
    }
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
