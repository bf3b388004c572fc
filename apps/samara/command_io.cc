#include "apps/samara/command_io.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "apps/samara/commands.h"
#include "apps/samara/exit_codes.h"

namespace samara::cli {
namespace {

const CommandFiles* g_active = nullptr;

// The spelling-independent name of a path that may not exist yet.
std::string Normalized(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p =
      std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? path : p.lexically_normal().string();
}

[[noreturn]] void Refuse(const std::string& message) { throw CommandError{message, kExitBadInput}; }

}  // namespace

CommandFiles::CommandFiles(CLI::App* cmd) : cmd_(cmd) {
  cmd_->add_flag("--force", force_,
                 "replace existing output files (each by an atomic rename; never an input)");
}

CommandFiles& CommandFiles::For(CLI::App* cmd) {
  static std::vector<std::unique_ptr<CommandFiles>> all;
  for (const auto& f : all) {
    if (f->cmd_ == cmd) return *f;
  }
  all.push_back(std::unique_ptr<CommandFiles>(new CommandFiles(cmd)));
  return *all.back();
}

CLI::Option* CommandFiles::Input(CLI::Option* option) {
  inputs_.push_back(option);
  return option;
}

CLI::Option* CommandFiles::Output(CLI::Option* option) {
  outputs_.push_back(option);
  return option;
}

CLI::Option* CommandFiles::OutputDir(CLI::Option* option) {
  output_dirs_.push_back(option);
  return option;
}

void CommandFiles::Run(std::function<void()> work) {
  cmd_->callback([this, work = std::move(work)] {
    CheckOrThrow();
    struct Active {
      explicit Active(const CommandFiles* files) { g_active = files; }
      ~Active() { g_active = nullptr; }
    } active(this);
    work();
  });
}

const CommandFiles* CommandFiles::Active() { return g_active; }

ExistingOutput CommandFiles::existing() const {
  return force_ ? ExistingOutput::kReplace : ExistingOutput::kRefuse;
}

std::vector<CommandFiles::Named> CommandFiles::Given(
    const std::vector<CLI::Option*>& options) const {
  std::vector<Named> given;
  for (const CLI::Option* option : options) {
    for (const std::string& path : option->results()) {
      if (!path.empty()) given.push_back({option->get_name(), path});
    }
  }
  return given;
}

std::vector<FileIdentity> CommandFiles::InputIdentities() const {
  std::vector<FileIdentity> ids;
  for (const Named& input : Given(inputs_)) {
    if (std::optional<FileIdentity> id = IdentifyFile(input.path)) ids.push_back(*id);
  }
  return ids;
}

bool CommandFiles::IsDeclaredOutput(const std::string& path) const {
  for (const Named& output : Given(outputs_)) {
    if (output.path == path) return true;
  }
  const std::string normalized = Normalized(path);
  for (const Named& dir : Given(output_dirs_)) {
    const std::string prefix = Normalized(dir.path) + "/";
    if (normalized.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

void CommandFiles::CheckOrThrow() const {
  struct Known {
    Named named;
    std::optional<FileIdentity> id;
  };
  std::vector<Known> inputs;
  for (const Named& input : Given(inputs_)) inputs.push_back({input, IdentifyFile(input.path)});

  std::vector<Known> outputs;
  for (const Named& output : Given(outputs_)) {
    const std::optional<FileIdentity> id = IdentifyFile(output.path);
    if (id && id->directory) {
      Refuse(fmt::format("{}: is a directory ({} names the file to write)", output.path,
                         output.option));
    }
    for (const Known& input : inputs) {
      if (id && input.id && *id == *input.id) {
        Refuse(
            fmt::format("{}: {} is the same file as the input {} ({}); refusing to write "
                        "over an input, even with --force",
                        output.path, output.option, input.named.path, input.named.option));
      }
    }
    for (const Known& other : outputs) {
      if ((id && other.id && *id == *other.id) ||
          Normalized(output.path) == Normalized(other.named.path)) {
        Refuse(fmt::format("{}: given to both {} and {}; each output needs its own file",
                           output.path, other.named.option, output.option));
      }
    }
    const bool stream = id && !id->regular;  // a device or FIFO: written in place
    if (!force_ && !stream && NameExists(output.path)) {
      Refuse(ExistsError(output.path).message());
    }
    if (!stream) {
      // Fail now, not after the work, when the file cannot be created.
      std::string target = output.path;
      std::error_code ec;
      if (std::filesystem::is_symlink(target, ec)) {
        const auto resolved = std::filesystem::canonical(target, ec);
        if (!ec) target = resolved.string();
      }
      const std::string dir = DirectoryOf(target);
      const std::optional<FileIdentity> dir_id = IdentifyFile(dir);
      if (!dir_id || !dir_id->directory) {
        Refuse(fmt::format("{}: cannot create a file in '{}': the directory does not exist",
                           output.path, dir));
      }
      if (::access(dir.c_str(), W_OK) != 0) {
        Refuse(fmt::format("{}: cannot write in '{}': {}", output.path, dir, std::strerror(errno)));
      }
    }
    outputs.push_back({output, id});
  }

  for (const Named& dir : Given(output_dirs_)) {
    const std::optional<FileIdentity> id = IdentifyFile(dir.path);
    if (id && !id->directory) {
      Refuse(fmt::format("{}: {} names a directory, and this is a file", dir.path, dir.option));
    }
  }
}

CommandFiles& DeclareFiles(CLI::App* cmd, const std::vector<std::string>& inputs,
                           const std::vector<std::string>& outputs,
                           const std::vector<std::string>& output_dirs) {
  CommandFiles& files = CommandFiles::For(cmd);
  for (const std::string& name : inputs) files.Input(cmd->get_option(name));
  for (const std::string& name : outputs) files.Output(cmd->get_option(name));
  for (const std::string& name : output_dirs) files.OutputDir(cmd->get_option(name));
  return files;
}

Status WriteOutput(const std::string& path, std::string_view contents) {
  const CommandFiles* files = CommandFiles::Active();
  if (files == nullptr || !files->IsDeclaredOutput(path)) {
    return InternalError(fmt::format("{}: not declared as an output of this command", path));
  }
  return WriteOutputFile(path, contents, files->existing());
}

void WriteOutputOrThrow(const std::string& path, std::string_view contents) {
  if (Status s = WriteOutput(path, contents); !s.ok()) {
    throw CommandError{s.message(), kExitBadInput};
  }
}

}  // namespace samara::cli
