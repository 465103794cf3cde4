// Minimal stand-in for tools/sideslip/main.cpp: only the `dbc` subcommand, so it can be tested
// before (and independently of) the full CLI.
#include <CLI/CLI.hpp>

#include "sideslip/cmd_dbc.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sideslip (dbc test driver)"};
  app.require_subcommand(1);
  register_dbc_command(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
