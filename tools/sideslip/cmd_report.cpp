// sideslip report: the self-contained HTML report (docs/report.md). The page is drawn by the
// Python package (python/sideslip/report.py, pandas + inline SVG), so this command hands its
// arguments to that module unchanged: one implementation, reachable from the CLI and Python.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "host/errors.hpp"
#include "sideslip/commands.hpp"

#ifndef SIDESLIP_PYTHON
#define SIDESLIP_PYTHON "/usr/bin/python3"
#endif

namespace sideslip::cli {

namespace {
// Runs report.main(argv); a missing package is exit 2 with what to do, as any input error.
constexpr const char* kLauncher =
    "import sys\n"
    "try:\n"
    "    from sideslip import report\n"
    "except ImportError as e:\n"
    "    print('sideslip: error: report: the sideslip Python package is not importable (' +\n"
    "          str(e) + '); build with -DSIDESLIP_BUILD_PYTHON=ON or install it with '\n"
    "          '`python3 -m pip install --no-build-isolation .` (docs/python.md)',\n"
    "          file=sys.stderr)\n"
    "    sys.exit(2)\n"
    "sys.exit(report.main(sys.argv[1:]))\n";

[[noreturn]] void run(const std::vector<std::string>& args) {
  const char* env_python = std::getenv("SIDESLIP_PYTHON");
  const std::string python = env_python != nullptr && *env_python ? env_python : SIDESLIP_PYTHON;
#ifdef SIDESLIP_PYTHON_PACKAGE_DIR
  // A build tree's package first (the installed one, if any, after it).
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = std::string(SIDESLIP_PYTHON_PACKAGE_DIR) +
                           (old != nullptr && *old ? std::string(":") + old : std::string());
  ::setenv("PYTHONPATH", path.c_str(), 1);
#endif
  std::vector<std::string> argv_s = {python, "-c", kLauncher};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_s.size() + 1);
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(python.c_str(), argv.data());
  throw host::InputError(
      fmt::format("report: cannot run {} ({}); set SIDESLIP_PYTHON", python, std::strerror(errno)));
}
}  // namespace

void register_report_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Self-contained HTML report: `report drive --dataset DIR|--log LOG ...` or "
      "`report fleet --summary S` (`report drive --help`; docs/report.md)");
  // Everything after `report` goes to the Python module's own parser (its --help included).
  cmd->prefix_command();
  cmd->set_help_flag();
  cmd->callback([cmd]() { run(cmd->remaining()); });
}

}  // namespace sideslip::cli
