// No output destroys data, for every command that writes one: an output
// that is the same file as an input (however spelled, a hard link or a
// symlink) is refused even with --force; an existing output is refused
// without --force and replaced with it; the input's bytes never change.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "apps/samara/exit_codes.h"
#include "lcmtypes/channels.h"
#include "lib/logio/event_log.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

namespace fs = std::filesystem;

const std::string kData = SAMARA_DATASETS_DIR;

template <typename Msg>
void Put(logio::EventLogWriter* w, const char* channel, const Msg& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  ASSERT_TRUE(w->Write(channel, m.utime, buf.data(), buf.size()).ok());
}

// A recorded wing run `samara reduce` accepts: the rig file with the cell
// geometry, rest, one speed (settle, measure), rest, done; the cell at
// 1 kHz for 12 s (about 1.3 MB).
void WriteRunLog(const std::string& path) {
  auto w = logio::EventLogWriter::Create(path, false);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  constexpr int64_t t0 = 1'700'000'000'000'000, s = 1'000'000;
  samara::log_info_t info{};
  info.utime = t0;
  info.software_version = "test";
  info.rig_file_name = "rig.toml";
  info.rig_file_toml = "[sim.load_cell]\narm_m = 0.150\nthrust_axis = \"Tx\"\nthrust_sign = 1\n";
  Put(w->get(), channels::kLogInfo, info);
  struct Phase {
    int64_t at;
    int step;
    int8_t phase;
    double rate;
  };
  const std::vector<Phase> phases = {
      {0, -1, 0, 0}, {2 * s, 0, 1, 20}, {4 * s, 0, 2, 20}, {9 * s, 1, 0, 0}, {12 * s, 1, 3, 0}};
  size_t next = 0;
  for (int64_t t = 0; t <= 12 * s; t += 1000) {
    while (next < phases.size() && phases[next].at <= t) {
      samara::run_marker_t m{};
      m.utime = t0 + t;
      m.step = phases[next].step;
      m.kind = "wing";
      m.config = "w3_b20";
      m.wing = "w3";
      m.beta_deg = 20;
      m.setpoint_rate_rad_per_s = phases[next].rate;
      m.setpoint_voltage_V = NAN;
      m.phase = phases[next].phase;
      m.planned_duration_s = NAN;
      Put(w->get(), channels::kRunMarker, m);
      ++next;
    }
    const double rate = t >= 2 * s && t < 9 * s ? 20.0 : 0.0;
    samara::force_torque_t ft{};
    ft.utime = t0 + t;
    ft.sequence = static_cast<int32_t>(t / 1000);
    ft.torque[0] = 3e-4 * rate * rate * 0.150;
    ft.torque[2] = 2e-5 * rate * rate;
    Put(w->get(), channels::kForceTorque, ft);
    if (t % 20000 == 0) {
      samara::turntable_state_t tt{};
      tt.utime = t0 + t;
      tt.rate_rad_per_s = rate;
      tt.commanded_rate_rad_per_s = rate;
      Put(w->get(), channels::kTurntableState, tt);
    }
  }
  ASSERT_TRUE((*w)->Close().ok());
}

std::string Expand(std::string text, const std::string& dir) {
  for (std::size_t at = text.find('@'); at != std::string::npos;
       at = text.find('@', at + dir.size())) {
    text.replace(at, 1, dir);
  }
  return text;
}

// A command, its inputs and which of its options writes a file.
struct Writer {
  const char* name;
  std::vector<std::pair<std::string, std::string>> copies;  // temp name, file under datasets/
  std::vector<std::pair<std::string, std::string>> texts;   // temp name, contents
  bool run_log = false;                                     // write @/run.lcm
  std::vector<std::string> args;                            // "@" = the temp dir
  std::string input;                                        // the input the output is aimed at
  std::string option;                                       // the output option
};

void PrintTo(const Writer& w, std::ostream* os) { *os << w.name; }

std::vector<Writer> Writers() {
  const char* prop_json =
      R"({"c1": 6.23e-8, "c2": 0.535, "c3": 2.32e-10, "kappa_p": 1.2, "radius": 0.02,
          "rho": 1.204, "k_m": 6.58e-4, "R_m": 0.87})";
  return {
      {"SysidCtcqOut",
       {{"P.csv", "/sysid/wing/points.csv"}},
       {},
       false,
       {"sysid", "ctcq", "--points", "@/P.csv"},
       "P.csv",
       "--out"},
      {"SysidCtcqJson",
       {{"P.csv", "/sysid/wing/points.csv"}},
       {},
       false,
       {"sysid", "ctcq", "--points", "@/P.csv"},
       "P.csv",
       "--json"},
      {"SysidWing",
       {{"C.csv", "/sysid/wing/coeffs.csv"}, {"W.csv", "/sysid/wing/geometry.csv"}},
       {},
       false,
       {"sysid", "wing", "--coeffs", "@/C.csv", "--geometry", "@/W.csv"},
       "W.csv",
       "--json"},
      {"SysidMotor",
       {{"M.csv", "/sysid/motor/motor.csv"}},
       {},
       false,
       {"sysid", "motor", "--input", "@/M.csv"},
       "M.csv",
       "--json"},
      {"SysidTare",
       {{"T.csv", "/sysid/tare/tare.csv"}},
       {},
       false,
       {"sysid", "tare", "--input", "@/T.csv"},
       "T.csv",
       "--json"},
      {"SysidProp",
       {{"P.csv", "/sysid/propeller/points.csv"}, {"motor.json", "/sysid/propeller/motor.json"}},
       {},
       false,
       {"sysid", "prop", "--input", "@/P.csv", "--motor", "@/motor.json", "--radius", "0.02"},
       "motor.json",
       "--json"},
      {"ModelWing",
       {{"W.csv", "/sysid/wing/geometry.csv"}},
       {},
       false,
       {"model", "wing", "--geometry", "@/W.csv", "--wing", "w3", "--beta-deg", "20", "--cl0",
        "0.1", "--cl1", "1.7", "--cd0", "0.04", "--cd1", "1.1"},
       "W.csv",
       "--json"},
      {"ModelProp",
       {},
       {{"prop.json", prop_json}},
       false,
       {"model", "prop", "--prop", "@/prop.json", "--u-m", "2", "--v-s", "0"},
       "prop.json",
       "--json"},
      {"Cal", {{"FT.cal", "/cal/FT99999.cal"}}, {}, false, {"cal", "@/FT.cal"}, "FT.cal", "--json"},
      {"ReduceOut", {}, {}, true, {"reduce", "@/run.lcm"}, "run.lcm", "--out"},
      {"ReduceJson",
       {},
       {},
       true,
       {"reduce", "@/run.lcm", "--out", "@/points.csv"},
       "run.lcm",
       "--json"},
      {"DesignJson",
       {{"S.toml", "/design/paper.toml"}},
       {},
       false,
       {"design", "@/S.toml"},
       "S.toml",
       "--json"},
      {"DesignEvaluateJson",
       {{"S.toml", "/design/paper.toml"}, {"D.toml", "/design/prototype.toml"}},
       {},
       false,
       {"design", "@/S.toml", "--evaluate", "@/D.toml"},
       "D.toml",
       "--json"},
  };
}

class CliOutputsTest : public ::testing::TestWithParam<Writer> {
 protected:
  void SetUp() override {
    const Writer& w = GetParam();
    for (const auto& [name, source] : w.copies) fs::copy_file(kData + source, dir_.File(name));
    for (const auto& [name, text] : w.texts) dir_.Write(name, text);
    if (w.run_log) WriteRunLog(dir_.File("run.lcm"));
    input_bytes_ = ReadWholeFile(dir_.File(w.input));
    ASSERT_FALSE(input_bytes_.empty());
  }
  CliRun Run(const std::string& output, bool force) {
    std::vector<std::string> args;
    for (const std::string& a : GetParam().args) args.push_back(Expand(a, dir_.path()));
    args.push_back(GetParam().option);
    args.push_back(output);
    if (force) args.push_back("--force");
    return RunCli(args, dir_);
  }
  void ExpectRefused(const CliRun& run, const std::string& message) {
    EXPECT_EQ(run.exit_code, cli::kExitBadInput) << run.out << run.err;
    const std::vector<std::string> lines = Lines(run.err);
    ASSERT_EQ(lines.size(), 1u) << run.err;
    EXPECT_EQ(lines[0].rfind("samara: ", 0), 0u) << run.err;
    EXPECT_NE(lines[0].find(message), std::string::npos) << run.err;
    EXPECT_EQ(ReadWholeFile(dir_.File(GetParam().input)), input_bytes_) << "the input changed";
  }
  // Nothing but the files the test made (no temporary file left behind).
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_.path())) {
      const std::string name = e.path().filename().string();
      if (name.rfind("stdout.", 0) != 0 && name.rfind("stderr.", 0) != 0) names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  TempDir dir_;
  std::string input_bytes_;
};

TEST_P(CliOutputsTest, AnOutputOverItsInputIsRefusedEvenWithForce) {
  const std::string& input = GetParam().input;
  const std::string entries_before = fmt::format("{}", fmt::join(Entries(), ","));
  // The same path, another spelling of it, a symlink and a hard link to it.
  ASSERT_EQ(::symlink(dir_.File(input).c_str(), dir_.File("symlink").c_str()), 0);
  ASSERT_EQ(::link(dir_.File(input).c_str(), dir_.File("hardlink").c_str()), 0);
  for (const std::string& output : {dir_.File(input), dir_.path() + "/./" + input,
                                    dir_.File("symlink"), dir_.File("hardlink")}) {
    for (bool force : {false, true}) {
      SCOPED_TRACE(output + (force ? " --force" : ""));
      ExpectRefused(Run(output, force), "is the same file as the input");
    }
  }
  fs::remove(dir_.File("symlink"));
  fs::remove(dir_.File("hardlink"));
  EXPECT_EQ(fmt::format("{}", fmt::join(Entries(), ",")), entries_before);
}

TEST_P(CliOutputsTest, AnExistingOutputIsKeptWithoutForceAndReplacedWithIt) {
  const std::string out = dir_.File("precious.out");
  dir_.Write("precious.out", "results of last week\n");
  struct stat before{};
  ASSERT_EQ(::stat(out.c_str(), &before), 0);
  ExpectRefused(Run(out, false), out + ": exists; pass --force to replace it");
  EXPECT_EQ(ReadWholeFile(out), "results of last week\n");

  const CliRun forced = Run(out, true);
  ASSERT_EQ(forced.exit_code, cli::kExitOk) << forced.err;
  const std::string written = ReadWholeFile(out);
  EXPECT_NE(written, "results of last week\n");
  EXPECT_FALSE(written.empty());
  EXPECT_EQ(ReadWholeFile(dir_.File(GetParam().input)), input_bytes_);
  // Replaced by a rename (a new inode), not rewritten in place: a reader of
  // the old file never sees it half-written.
  struct stat after{};
  ASSERT_EQ(::stat(out.c_str(), &after), 0);
  EXPECT_NE(after.st_ino, before.st_ino);
  for (const std::string& name : Entries())
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
}

TEST_P(CliOutputsTest, AMissingDirectoryFailsBeforeAnyWork) {
  const std::string out = dir_.File("no/such/dir/out");
  const CliRun run = Run(out, false);
  ExpectRefused(run, "the directory does not exist");
  EXPECT_EQ(run.out, "") << "the command ran before its output was checked";
}

INSTANTIATE_TEST_SUITE_P(EveryCommand, CliOutputsTest, ::testing::ValuesIn(Writers()),
                         [](const ::testing::TestParamInfo<Writer>& info) {
                           return std::string(info.param.name);
                         });

// The case that lost a raw log: `reduce LOG --out LOG` replaced an 18 MB
// log by a 1 kB CSV with exit 0.
TEST(CliOutputFilesTest, ReduceNeverReplacesItsLog) {
  TempDir dir;
  const std::string log = dir.File("w3_b20.lcm");
  WriteRunLog(log);
  const std::string bytes = ReadWholeFile(log);
  ASSERT_GT(bytes.size(), 1'000'000u);
  for (const std::vector<std::string>& extra : {std::vector<std::string>{}, {"--force"}}) {
    std::vector<std::string> args = {"reduce", log, "--out", log};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun run = RunCli(args, dir);
    EXPECT_EQ(run.exit_code, cli::kExitBadInput);
    EXPECT_EQ(run.err, "samara: " + log + ": --out is the same file as the input " + log +
                           " (log); refusing to write over an input, even with --force\n");
    EXPECT_EQ(ReadWholeFile(log), bytes);
  }
  // And the log reduces where it should.
  const CliRun ok = RunCli({"reduce", log, "--out", dir.File("points.csv")}, dir);
  EXPECT_EQ(ok.exit_code, cli::kExitOk) << ok.err;
  EXPECT_EQ(ReadWholeFile(log), bytes);
}

TEST(CliOutputFilesTest, TwoOutputsOfOneFileAreRefused) {
  TempDir dir;
  fs::copy_file(kData + "/sysid/wing/points.csv", dir.File("P.csv"));
  const CliRun run = RunCli({"sysid", "ctcq", "--points", dir.File("P.csv"), "--out", dir.File("x"),
                             "--json", dir.path() + "/./x", "--force"},
                            dir);
  EXPECT_EQ(run.exit_code, cli::kExitBadInput);
  EXPECT_NE(run.err.find("given to both --out and --json"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir.File("x")));
}

TEST(CliOutputFilesTest, AStreamIsWrittenInPlace) {
  // A FIFO exists but holds no data: no --force needed, and it stays a
  // FIFO (a FIFO of the test's own, never a device of the machine).
  TempDir dir;
  fs::copy_file(kData + "/sysid/tare/tare.csv", dir.File("T.csv"));
  const std::string fifo = dir.File("results.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);  // so the writer's open returns
  ASSERT_GE(reader, 0);
  const CliRun run = RunCli({"sysid", "tare", "--input", dir.File("T.csv"), "--json", fifo}, dir);
  EXPECT_EQ(run.exit_code, cli::kExitOk) << run.err;
  std::string json;
  char buffer[4096];
  for (ssize_t n; (n = ::read(reader, buffer, sizeof buffer)) > 0;) json.append(buffer, n);
  ::close(reader);
  EXPECT_NE(json.find("\"k_d\""), std::string::npos) << json;
  struct stat info{};
  ASSERT_EQ(::lstat(fifo.c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode));
}

// export --out DIR: a CSV already in DIR is never replaced without
// --force, and the log itself is never an output.
TEST(CliOutputFilesTest, ExportKeepsExistingCsvAndItsLog) {
  TempDir dir;
  fs::create_directories(dir.File("csv"));
  const std::string log = dir.File("csv/SAMARA_FT.csv");  // a log named like its own CSV
  WriteRunLog(log);
  const std::string bytes = ReadWholeFile(log);
  for (bool force : {false, true}) {
    std::vector<std::string> args = {"export", log, "--out", dir.File("csv")};
    if (force) args.push_back("--force");
    const CliRun run = RunCli(args, dir);
    EXPECT_EQ(run.exit_code, cli::kExitBadInput);
    EXPECT_EQ(Lines(run.err).size(), 1u) << run.err;
    EXPECT_NE(run.err.find("SAMARA_FT.csv: is an input of this export"), std::string::npos)
        << run.err;
    EXPECT_EQ(ReadWholeFile(log), bytes);
  }
  const std::string out = dir.File("out");
  const std::string log2 = dir.File("run.lcm");
  fs::copy_file(log, log2);
  fs::create_directories(out);
  dir.Write("out/SAMARA_RUN_MARKER.csv", "mine\n");
  const CliRun kept = RunCli({"export", log2, "--out", out}, dir);
  EXPECT_EQ(kept.exit_code, cli::kExitBadInput);
  EXPECT_NE(kept.err.find("SAMARA_RUN_MARKER.csv: exists; pass --force to replace it"),
            std::string::npos)
      << kept.err;
  EXPECT_EQ(ReadWholeFile(out + "/SAMARA_RUN_MARKER.csv"), "mine\n");
  EXPECT_FALSE(fs::exists(out + "/SAMARA_FT.csv")) << "nothing is written when one CSV is refused";
  const CliRun forced = RunCli({"export", log2, "--out", out, "--force"}, dir);
  EXPECT_EQ(forced.exit_code, cli::kExitOk) << forced.err;
  EXPECT_EQ(ReadWholeFile(out + "/SAMARA_RUN_MARKER.csv").rfind("utime,", 0), 0u);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace samara::testing
