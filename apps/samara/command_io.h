// The files a `samara` command reads and writes, declared with its options
// and checked before it does any work, so that no output destroys data
// (README, "The samara command"):
//  - an output that is the same file as an input (device and inode, so
//    symlinks, hard links and "./x" against "x" are caught) is refused, even
//    with --force; so are two outputs naming one file;
//  - an existing output is refused without --force; with --force it is
//    replaced, when the command writes it, by an atomic rename;
//  - without --force the final write never replaces a file that appeared
//    while the command ran (renameat2 RENAME_NOREPLACE, or link()).
// A device or FIFO (`--json /dev/stdout`) is a stream, not data: it is
// written in place.
//
// A command declares them by the names of its options, once they exist:
//
//   DeclareFiles(cmd, {"--points"}, {"--out", "--json"})   // adds --force
//       .Run([o] { RunCtcq(*o); });                         // the checks, then the work
//
// and its work writes with WriteOutputOrThrow(path, text) (or
// WriteJsonOrThrow), which refuses a path that was not declared.
// (The sysid and model commands declare their options through CommandSpec,
// command_spec.h, which makes this call.)
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "lib/common/file_io.h"
#include "lib/common/status.h"

namespace samara::cli {

class CommandFiles {
 public:
  /// The declarations of `cmd` (one object per command, alive as long as
  /// the process); adds `--force` to it.
  static CommandFiles& For(CLI::App* cmd);

  /// `option` names a file the command reads.
  CLI::Option* Input(CLI::Option* option);
  /// `option` names a file the command writes (when given).
  CLI::Option* Output(CLI::Option* option);
  /// `option` names a directory the command writes files into; the command
  /// checks each file against InputIdentities() and force() itself (e.g.
  /// `export`, through logio::ExportOptions).
  CLI::Option* OutputDir(CLI::Option* option);

  /// Makes the command's callback: CheckOrThrow(), then `work`.
  void Run(std::function<void()> work);

  /// The checks of the file comment; throws CommandError (kExitBadInput)
  /// with one line naming the file and the option.
  void CheckOrThrow() const;

  bool force() const { return force_; }
  /// kReplace with --force, else kRefuse.
  ExistingOutput existing() const;
  /// The files the command reads that exist (for checks inside a library).
  std::vector<FileIdentity> InputIdentities() const;
  /// True when `path` was given to an Output option or lies in an OutputDir.
  bool IsDeclaredOutput(const std::string& path) const;

  /// The declarations of the command whose work is running, else nullptr.
  static const CommandFiles* Active();

 private:
  explicit CommandFiles(CLI::App* cmd);
  struct Named {
    std::string option;  // "--points", or a positional's name
    std::string path;
  };
  std::vector<Named> Given(const std::vector<CLI::Option*>& options) const;

  CLI::App* cmd_;
  bool force_ = false;
  std::vector<CLI::Option*> inputs_, outputs_, output_dirs_;
};

/// The files of `cmd`: the names of its options (e.g. "--points", or a
/// positional's name) that hold the files it reads, the files it writes and
/// the directories it writes into. A name the command lacks is a
/// programming error (CLI::OptionNotFound at start-up).
CommandFiles& DeclareFiles(CLI::App* cmd, const std::vector<std::string>& inputs,
                           const std::vector<std::string>& outputs,
                           const std::vector<std::string>& output_dirs = {});

/// Writes `contents` to `path`, an output declared by the running command,
/// as the file comment says. INTERNAL when `path` was not declared.
Status WriteOutput(const std::string& path, std::string_view contents);
/// WriteOutput, or a CommandError with its message.
void WriteOutputOrThrow(const std::string& path, std::string_view contents);

}  // namespace samara::cli
