// Campaign throughput (issue 6): the full 29-configuration simulated wing
// campaign through `samara run --time-scale 0` must run at least 100× faster
// than bench time (rig clock ÷ wall clock) with 0 messages lost; the tare,
// motor-sweep and propeller campaigns are timed too. A timing harness, not
// run by ctest (scripts/bench-campaign.sh runs it); exit 1 when a target is
// missed.
//
//   bench_campaign [--only wing|tare|motor|prop] [--out DIR] [--keep] [--min-speedup 100]
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Campaign {
  std::string kind, plan, rig;
};

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

uint64_t DirBytes(const fs::path& dir) {
  uint64_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() ? e.file_size() : 0;
  return n;
}

int RunSamara(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // Summary and progress lines to /dev/null: the harness prints the figures.
    FILE* null = std::fopen("/dev/null", "w");
    if (null != nullptr) {
      dup2(fileno(null), STDOUT_FILENO);
      dup2(fileno(null), STDERR_FILENO);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"samara run throughput on the simulated bench"};
  std::string only, out = (fs::temp_directory_path() / "samara_bench_campaign").string();
  bool keep = false;
  double min_speedup = 100.0;
  app.add_option("--only", only, "One campaign: wing, tare, motor or prop");
  app.add_option("--out", out, "Folder for the campaigns (replaced)");
  app.add_flag("--keep", keep, "Keep the recorded campaigns");
  app.add_option("--min-speedup", min_speedup, "Target for the wing campaign, rig s per wall s");
  CLI11_PARSE(app, argc, argv);

  const std::string data = SAMARA_DATASETS_DIR;
  const std::vector<Campaign> campaigns = {
      {"wing", data + "/plans/wing_campaign.toml", data + "/rigs/sim_wing.toml"},
      {"tare", data + "/plans/tare_campaign.toml", data + "/rigs/sim_prop.toml"},
      {"motor", data + "/plans/motor_sweep.toml", data + "/rigs/sim_motor.toml"},
      {"prop", data + "/plans/prop_campaign.toml", data + "/rigs/sim_prop.toml"},
  };
  fs::remove_all(out);
  fs::create_directories(out);
  std::printf(
      "samara run --time-scale 0 on the simulated bench; load average before: %s; %u cores\n",
      LoadAverage().c_str(), std::thread::hardware_concurrency());
  std::printf("%-6s %5s %12s %10s %12s %12s %6s %10s  %s\n", "kind", "runs", "rig_time_s", "wall_s",
              "speedup_x", "messages", "lost", "MB", "load average after");
  bool ok = true;
  for (const Campaign& c : campaigns) {
    if (!only.empty() && c.kind != only) continue;
    const std::string dir = (fs::path(out) / c.kind).string();
    const auto t0 = std::chrono::steady_clock::now();
    const int code = RunSamara({SAMARA_CLI_PATH, "run", c.plan, "--rig", c.rig, "--out", dir,
                                "--time-scale", "0", "--yes", "--no-report"});
    const double process_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (code != 0) {
      std::printf("%-6s samara run exited %d\n", c.kind.c_str(), code);
      ok = false;
      continue;
    }
    std::ifstream in(dir + "/campaign.json");
    std::stringstream ss;
    ss << in.rdbuf();
    const nlohmann::json j = nlohmann::json::parse(ss.str());
    uint64_t messages = 0, lost = 0;
    for (const auto& r : j["runs"]) {
      messages += r["messages"].get<uint64_t>();
      lost += r["lost"].get<uint64_t>();
    }
    const double rig_s = j["rig_time_s"].get<double>();
    // The whole process, plan parsing and every run's validation included.
    const double speedup = rig_s / process_s;
    std::printf("%-6s %5zu %12.1f %10.2f %12.1f %12llu %6llu %10.1f  %s\n", c.kind.c_str(),
                j["runs"].size(), rig_s, process_s, speedup,
                static_cast<unsigned long long>(messages), static_cast<unsigned long long>(lost),
                DirBytes(dir) / 1e6, LoadAverage().c_str());
    if (lost != 0 || j["status"] != "complete") ok = false;
    if (c.kind == "wing" && speedup < min_speedup) {
      std::printf("wing: %.1fx is below the %.0fx target\n", speedup, min_speedup);
      ok = false;
    }
    if (!keep) fs::remove_all(dir);
  }
  if (!keep) fs::remove_all(out);
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
