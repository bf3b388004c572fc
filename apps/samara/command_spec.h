// One way to declare a command's options, so every command states the
// same things the same way: the files it reads and writes (checked by
// DeclareFiles before any work, with --force: command_io.h), its physical
// quantities (finite, signed as they must be, within their plausible range:
// lib/inputs/ranges.h), a solver choice, and --json.
//
//   auto o = std::make_shared<MotorOptions>();
//   CommandSpec cmd(sysid, "motor", "DC motor constants ...");
//   cmd.Input("--input", &o->input, "CSV with u_m,current,omega (V, A, rad/s)");
//   cmd.Json(&o->json);
//   cmd.Run([o] { RunMotor(*o); });
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/samara/sysid_cli_support.h"
#include "lib/inputs/ranges.h"

namespace samara::cli {

/// What sign a quantity must have (finiteness is always checked).
enum class Sign { kAny, kPositive, kNonNegative };

class CommandSpec {
 public:
  CommandSpec(CLI::App& parent, const std::string& name, const std::string& description);

  CLI::App* app() const { return cmd_; }

  /// A file the command reads, required.
  CLI::Option* Input(const std::string& flag, std::string* path, const std::string& help);
  /// A file the command reads when given.
  CLI::Option* OptionalInput(const std::string& flag, std::string* path, const std::string& help);
  /// A file the command writes when given.
  CLI::Option* Output(const std::string& flag, std::string* path, const std::string& help);
  /// --json FILE: the results as JSON.
  CLI::Option* Json(std::string* path, const std::string& help = "write the results as JSON");

  /// A number in `range` (its unit), finite and of `sign`; chain
  /// ->required() or ->capture_default_str() as the option needs.
  template <typename T>
  CLI::Option* Quantity(const std::string& flag, T* value, const std::string& help, Sign sign,
                        const inputs::PlausibleRange& range) {
    CLI::Option* option = cmd_->add_option(flag, *value, help);
    if (sign == Sign::kPositive) option->check(PositiveFiniteNumber());
    if (sign == Sign::kNonNegative) option->check(NonNegativeFiniteNumber());
    return option->check(PlausibleNumber(range));
  }
  /// --rho, air density in kg/m³ (default 1.204, shown in the help).
  CLI::Option* AirDensity(double* rho_kg_per_m3);

  /// --method: one of `methods` (case-insensitive), `default_name` when
  /// not given.
  template <typename E>
  CLI::Option* Method(E* value, const std::string& help, const std::map<std::string, E>& methods,
                      const std::string& default_name) {
    std::vector<std::string> names;
    for (const auto& entry : methods) names.push_back(entry.first);
    return cmd_->add_option("--method", *value, help)
        ->transform(CLI::CheckedTransformer(methods, CLI::ignore_case)
                        .description("{" + CLI::detail::join(names, ", ") + "}"))
        ->default_str(default_name);
  }

  /// Declares the files (adding --force) and makes the command run the
  /// file checks, then `work`.
  void Run(std::function<void()> work);

 private:
  CLI::App* cmd_;
  std::vector<std::string> inputs_, outputs_;
};

}  // namespace samara::cli
