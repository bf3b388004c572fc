// samara — the lab operator's command line. See docs/cli.md for
// the contract; `samara --help` and `samara CMD --help` for the details.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"

namespace {

using samara::cli::kExitUsage;

// The command the parse reached: "samara sysid wing" is the wing
// subcommand, whose options the suggestions come from.
const CLI::App* DeepestCommand(const CLI::App& app) {
  const CLI::App* cmd = &app;
  for (;;) {
    const std::vector<CLI::App*> parsed = cmd->get_subcommands();
    if (parsed.empty()) return cmd;
    cmd = parsed.front();
  }
}

std::string CommandPath(const CLI::App* cmd) {
  std::string path;
  for (const CLI::App* c = cmd; c != nullptr && c->get_parent() != nullptr; c = c->get_parent()) {
    path = path.empty() ? c->get_name() : c->get_name() + " " + path;
  }
  return path;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The candidate closest to `word`, when close enough to be a typo.
std::string Closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = EditDistance(word, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::vector<std::string> OptionNames(const CLI::App* cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* option : cmd->get_options()) {
    for (const std::string& l : option->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : option->get_snames()) names.push_back("-" + s);
  }
  return names;
}

std::vector<std::string> SubcommandNames(const CLI::App* cmd) {
  std::vector<std::string> names;
  for (const CLI::App* sub : cmd->get_subcommands([](const CLI::App*) { return true; })) {
    if (!sub->get_name().empty()) names.push_back(sub->get_name());
  }
  return names;
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// One line on stderr, "samara: CMD: what is wrong; the fix", and kExitUsage:
// CLI11 parses, this only words its findings for an operator.
int ReportUsageError(const CLI::App& app, const CLI::ParseError& error) {
  const CLI::App* cmd = DeepestCommand(app);
  const std::string path = CommandPath(cmd);
  const std::string where = path.empty() ? "" : path + ": ";
  const std::string help = fmt::format("samara {}{}--help", path, path.empty() ? "" : " ");
  std::string message;
  std::vector<std::string> unknown;
  for (const CLI::App* c = cmd; c != nullptr; c = c->get_parent()) {
    for (const std::string& arg : c->remaining()) unknown.push_back(arg);
  }
  const auto option = std::find_if(unknown.begin(), unknown.end(), [](const std::string& a) {
    return a.size() > 1 && a[0] == '-';
  });
  const std::vector<std::string> commands = SubcommandNames(cmd);
  if (option != unknown.end()) {
    const std::string name = option->substr(0, option->find('='));
    const std::string closest = Closest(name, OptionNames(cmd));
    message = closest.empty() ? fmt::format("unknown option {} (see {})", name, help)
                              : fmt::format("unknown option {}; did you mean {}? (see {})", name,
                                            closest, help);
  } else if (!unknown.empty() && !commands.empty() && cmd->get_subcommands().empty()) {
    const std::string closest = Closest(unknown.front(), commands);
    message = fmt::format("unknown command '{}'; {}the commands are {}", unknown.front(),
                          closest.empty() ? "" : fmt::format("did you mean '{}'? ", closest),
                          Join(commands));
  } else if (!unknown.empty()) {
    message = fmt::format("unexpected argument '{}' (see {})", unknown.front(), help);
  } else if (!commands.empty() && cmd->get_subcommands().empty()) {
    message = fmt::format("a command is required: {} (see {})", Join(commands), help);
  } else {
    message = fmt::format("{} (see {})", error.what(), help);
  }
  std::fprintf(stderr, "samara: %s%s\n", where.c_str(), message.c_str());
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "samara — bench data acquisition and system identification for the revolving-wing drone",
      "samara"};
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
  samara::cli::AddDoctorCommand(app);
  samara::cli::AddDashboardCommand(app);
  samara::cli::AddDesignCommand(app);
  samara::cli::AddExperimentCommand(app);
  samara::cli::AddRunCommand(app);
  samara::cli::AddReplayCommand(app);
  samara::cli::AddHilCommand(app);
  samara::cli::AddKeyCommand(app);

  if (argc <= 1) {
    // A bare `samara` is a request for help, not a mistake.
    std::cout << app.help();
    return samara::cli::kExitOk;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version: on stdout, exit 0
  } catch (const CLI::ParseError& e) {
    return ReportUsageError(app, e);
  } catch (const samara::cli::CommandError& e) {
    std::fprintf(stderr, "samara: %s\n", e.message.c_str());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "samara: %s\n", e.what());
    return samara::cli::kExitBadInput;
  }
  return samara::cli::kExitOk;
}
