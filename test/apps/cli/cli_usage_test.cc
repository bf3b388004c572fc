// The command line as operators expect it: a mistyped option or command
// names itself and the closest valid one, every usage error is one line
// starting with "samara:" and exits kExitUsage, a bare `samara` is help.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "apps/samara/exit_codes.h"
#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

struct UsageCase {
  const char* name;
  std::vector<std::string> args;
  std::string message;  // the one stderr line contains this
};

void PrintTo(const UsageCase& c, std::ostream* os) { *os << c.name; }

std::vector<UsageCase> Cases() {
  return {
      {"MistypedOptionSuggestsTheClosest",
       {"sysid", "wing", "--coefs", "C.csv", "--geometry", "W.csv"},
       "samara: sysid wing: unknown option --coefs; did you mean --coeffs?"},
      {"MistypedOptionWithAValue",
       {"drive", "rig.toml", "--timescale", "20"},
       "samara: drive: unknown option --timescale; did you mean --time-scale?"},
      {"MistypedOptionWithEquals",
       {"sysid", "ctcq", "--point=P.csv"},
       "samara: sysid ctcq: unknown option --point; did you mean --points?"},
      {"UnknownOptionFarFromAll",
       {"log", "--out", "x.log", "--zzzzzzzzzz"},
       "samara: log: unknown option --zzzzzzzzzz (see samara log --help)"},
      {"MistypedCommand",
       {"sysidd"},
       "samara: unknown command 'sysidd'; did you mean 'sysid'? the commands are sysid, model, "
       "cal, drive, log, export, reduce"},
      {"MistypedSubcommand",
       {"sysid", "wingg"},
       "samara: sysid: unknown command 'wingg'; did you mean 'wing'? the commands are ctcq, wing, "
       "motor, tare, prop"},
      {"UnknownCommandListsThemAll",
       {"frobnicate"},
       "samara: unknown command 'frobnicate'; the commands are sysid, model, cal, drive, log, "
       "export, reduce"},
      {"MissingSubcommand", {"model"}, "samara: model: a command is required: wing, prop"},
      {"MissingRequiredOption",
       {"sysid", "wing", "--geometry", "W.csv"},
       "samara: sysid wing: --coeffs is required (see samara sysid wing --help)"},
      {"BadOptionValue",
       {"sysid", "wing", "--coeffs", "C.csv", "--geometry", "W.csv", "--rho", "-1"},
       "samara: sysid wing: --rho: '-1' must be positive"},
      {"ExtraArgument", {"cal", "a.cal", "b.cal"}, "samara: cal: unexpected argument 'b.cal'"},
  };
}

class CliUsageTest : public ::testing::TestWithParam<UsageCase> {};

TEST_P(CliUsageTest, OneLineStartingWithSamaraAndExitUsage) {
  const UsageCase& c = GetParam();
  TempDir dir;
  const CliRun run = RunCli(c.args, dir);
  EXPECT_EQ(run.exit_code, cli::kExitUsage) << run.err;
  const std::vector<std::string> lines = Lines(run.err);
  ASSERT_EQ(lines.size(), 1u) << run.err;
  EXPECT_EQ(lines[0].rfind("samara: ", 0), 0u) << run.err;
  EXPECT_NE(lines[0].find(c.message), std::string::npos)
      << "stderr: " << run.err << "\nexpected to contain: " << c.message;
  EXPECT_EQ(run.out, "");
}

INSTANTIATE_TEST_SUITE_P(Mistakes, CliUsageTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<UsageCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(CliHelpTest, BareSamaraPrintsTheHelpOnStdout) {
  TempDir dir;
  const CliRun run = RunCli({}, dir);
  EXPECT_EQ(run.exit_code, cli::kExitOk);
  EXPECT_EQ(run.err, "");
  EXPECT_NE(run.out.find("Usage: samara"), std::string::npos) << run.out;
  for (const char* command :
       {"sysid", "model", "cal", "drive", "log", "export", "reduce", "design"}) {
    EXPECT_NE(run.out.find(command), std::string::npos) << command;
  }
}

TEST(CliHelpTest, HelpAndVersionExitZero) {
  TempDir dir;
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"sysid", "wing", "--help"}, {"--version"}}) {
    const CliRun run = RunCli(args, dir);
    EXPECT_EQ(run.exit_code, cli::kExitOk) << args.back();
    EXPECT_FALSE(run.out.empty());
    EXPECT_EQ(run.err, "");
  }
  // Every command that writes a file offers --force.
  for (const std::vector<std::string>& args : {std::vector<std::string>{"sysid", "ctcq", "--help"},
                                               {"sysid", "wing", "--help"},
                                               {"sysid", "motor", "--help"},
                                               {"sysid", "tare", "--help"},
                                               {"sysid", "prop", "--help"},
                                               {"model", "wing", "--help"},
                                               {"model", "prop", "--help"},
                                               {"cal", "--help"},
                                               {"reduce", "--help"},
                                               {"log", "--help"},
                                               {"export", "--help"},
                                               {"design", "--help"}}) {
    const CliRun run = RunCli(args, dir);
    EXPECT_NE(run.out.find("--force"), std::string::npos) << args[0] << " " << args[1];
  }
}

}  // namespace
}  // namespace samara::testing
