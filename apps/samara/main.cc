// samara — the lab operator's command line. See ../shared/spec/CLI.md for
// the contract; `samara --help` and `samara CMD --help` for the details.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "apps/samara/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"samara — bench data acquisition and system identification for the revolving-wing drone"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SAMARA_VERSION_STRING);

  // Each group adds its subcommands; a command's callback does the work and
  // throws CommandError on bad input.
  samara::cli::AddSysidCommands(app);
  samara::cli::AddModelCommands(app);
  samara::cli::AddCalCommand(app);
  samara::cli::AddDriveCommand(app);
  samara::cli::AddLogCommands(app);
  samara::cli::AddReduceCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const samara::cli::CommandError& e) {
    std::fprintf(stderr, "samara: %s\n", e.message.c_str());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "samara: %s\n", e.what());
    return 1;
  }
  return 0;
}
