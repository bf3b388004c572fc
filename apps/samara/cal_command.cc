// Placeholder until this command group lands; registers nothing.
#include "apps/samara/commands.h"

namespace samara::cli {
void AddCalCommand(CLI::App& app) {}
}  // namespace samara::cli
