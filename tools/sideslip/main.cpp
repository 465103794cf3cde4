// sideslip: host command-line tool (see docs/cli.md).
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "host/cli_count.hpp"
#include "host/errors.hpp"
#include "sideslip/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sideslip: vehicle sideslip-angle estimation with a factor-graph smoother"};
  app.require_subcommand(1);
  sideslip::cli::register_estimate_command(app);
  sideslip::cli::register_eval_command(app);
  sideslip::cli::register_convert_command(app);
  sideslip::cli::register_dbc_command(app);
  sideslip::cli::register_log_command(app);
#ifdef SIDESLIP_HAVE_SOCKETCAN
  sideslip::cli::register_replay_command(app);
#endif
  sideslip::cli::register_simulate_command(app);
  sideslip::cli::register_calibrate_command(app);
  sideslip::cli::register_consistency_command(app);
  sideslip::cli::register_tune_command(app);
  sideslip::cli::register_zoo_command(app);
  sideslip::cli::register_report_command(app);
  sideslip::host::check_numeric_options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {  // a command's own exit code (sideslip dbc)
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; a bad option or value is bad input: 2, as documented (CLI11's
    // own codes, 100 and up, would say nothing to a script).
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const sideslip::host::Refusal& e) {
    std::fprintf(stderr, "sideslip: refused: %s\n", e.what());
    return 1;
  } catch (const sideslip::host::InputError& e) {
    std::fprintf(stderr, "sideslip: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sideslip: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
