// Placeholder until this command group lands; registers nothing.
#include "apps/samara/commands.h"

namespace samara::cli {
void AddModelCommands(CLI::App& app) {}
}  // namespace samara::cli
