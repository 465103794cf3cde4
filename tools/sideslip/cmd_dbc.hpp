// `sideslip dbc FILE [--json]`: prints every message and signal the DBC parser understood, or
// "FILE:line:column: message" on stderr with exit code 1 (via CLI::RuntimeError, which
// CLI11_PARSE / App::exit turn into a silent exit code).
#pragma once

#include <CLI/CLI.hpp>

void register_dbc_command(CLI::App& app);
