// Placeholder until this command group lands; registers nothing.
#include "apps/samara/commands.h"

namespace samara::cli {
void AddSysidCommands(CLI::App& app) {}
}  // namespace samara::cli
