// sideslip log: read a CAN log of any supported format (candump, Vector ASC, BLF -- chosen by
// content) and print a summary, or rewrite it as candump or ASC.
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "canlog/vector_log.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {

struct LogArgs {
  std::string input;
  std::string to;
  std::string output;
};

void run(const LogArgs& a) {
  canlog::LogFormat format = canlog::LogFormat::kUnknown;
  const canlog::ReadResult r = canlog::read_log(a.input, &format);
  if (a.to.empty()) {
    std::printf("%s: %s, %zu frames, %zu skipped (error frames)\n", a.input.c_str(),
                canlog::log_format_name(format), r.frames.size(), r.skipped_count);
    return;
  }
  if (a.output.empty()) throw CLI::ValidationError("--to needs -o/--output FILE");
  if (a.to == "asc") {
    canlog::write_asc_file(a.output, r.frames);
  } else {
    canlog::write_candump_file(a.output, r.frames);
  }
  std::printf("%s: %zu frames written as %s\n", a.output.c_str(), r.frames.size(), a.to.c_str());
}

}  // namespace

void register_log_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "log", "Read a CAN log (candump, Vector ASC or BLF, by content): summary or conversion");
  auto args = std::make_shared<LogArgs>();
  cmd->add_option("log", args->input, "CAN log file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--to", args->to, "Rewrite as this format")
      ->check(CLI::IsMember({"candump", "asc"}));
  cmd->add_option("-o,--output", args->output, "Output file for --to");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
