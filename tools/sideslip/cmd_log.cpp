// sideslip log: read a CAN log of any supported format (candump, Vector ASC, BLF -- chosen by
// content) and print a summary, or rewrite it as candump or ASC.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "canlog/vector_log.hpp"
#include "host/errors.hpp"
#include "host/output_file.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {

struct LogArgs {
  std::string input;
  std::string to;
  std::string output;
};

void run(const LogArgs& a) {
  if (a.to.empty() && !a.output.empty()) {
    throw CLI::ValidationError(
        "-o/--output needs --to candump|asc (without it, log only prints "
        "a summary)");
  }
  if (!a.to.empty() && a.output.empty()) throw CLI::ValidationError("--to needs -o/--output FILE");
  host::refuse_output_clashes({{"--output", a.output}}, {{"LOG", a.input}});
  canlog::LogFormat format = canlog::LogFormat::kUnknown;
  const canlog::ReadResult r = canlog::read_log(a.input, &format);
  if (r.frames.empty() && r.skipped_count == 0) {
    // Exit 3, as for a corrupt log (docs/logs.md): an empty file or a bare BLF header.
    throw std::runtime_error(
        fmt::format("{}:0: no CAN frames: not a candump, ASC or BLF log", a.input));
  }
  if (a.to.empty()) {
    // Error frames counted alike whatever the format: candump keeps them as frames (flagged),
    // the ASC and BLF readers pass their error events over and count them.
    std::size_t kept_errors = 0;
    for (const canlog::LogFrame& f : r.frames) kept_errors += f.timed.frame.error ? 1U : 0U;
    std::printf("%s: %s, %zu frames, %zu error frames\n", a.input.c_str(),
                canlog::log_format_name(format), r.frames.size() - kept_errors,
                kept_errors + r.skipped_count);
    return;
  }
  // Written beside the target and renamed: a failed write (a full disk) keeps the old file.
  host::write_file_atomically(a.output, [&](const std::filesystem::path& p) {
    if (a.to == "asc") {
      canlog::write_asc_file(p.string(), r.frames);
    } else {
      canlog::write_candump_file(p.string(), r.frames);
    }
  });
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
