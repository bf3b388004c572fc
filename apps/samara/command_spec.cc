#include "apps/samara/command_spec.h"

#include <utility>

#include "apps/samara/command_io.h"

namespace samara::cli {

CommandSpec::CommandSpec(CLI::App& parent, const std::string& name, const std::string& description)
    : cmd_(parent.add_subcommand(name, description)) {}

CLI::Option* CommandSpec::Input(const std::string& flag, std::string* path,
                                const std::string& help) {
  return OptionalInput(flag, path, help)->required();
}

CLI::Option* CommandSpec::OptionalInput(const std::string& flag, std::string* path,
                                        const std::string& help) {
  inputs_.push_back(flag);
  return cmd_->add_option(flag, *path, help);
}

CLI::Option* CommandSpec::Output(const std::string& flag, std::string* path,
                                 const std::string& help) {
  outputs_.push_back(flag);
  return cmd_->add_option(flag, *path, help);
}

CLI::Option* CommandSpec::Json(std::string* path, const std::string& help) {
  return Output("--json", path, help);
}

CLI::Option* CommandSpec::AirDensity(double* rho_kg_per_m3) {
  return Quantity("--rho", rho_kg_per_m3, "air density, kg/m³", Sign::kPositive,
                  inputs::ranges::kAirDensity)
      ->capture_default_str();
}

void CommandSpec::Run(std::function<void()> work) {
  DeclareFiles(cmd_, inputs_, outputs_).Run(std::move(work));
}

}  // namespace samara::cli
