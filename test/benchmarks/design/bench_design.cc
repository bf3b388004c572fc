// `samara design` as a whole process on the paper's settings (target:
// ≤ 2 s on the 2-core bench machine, issue 9). Runs the built CLI --runs
// times and prints the wall and CPU time of each run, then min / median /
// max; --report adds the figures and report.html (gnuplot) to each run.
// A timing harness, not a test: scripts/bench-design.sh runs it.
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "test/apps/sysid/cli_runner.h"

int main(int argc, char** argv) {
  CLI::App app{"bench_design: wall time of `samara design datasets/design/paper.toml`"};
  int runs = 5;
  bool report = false;
  std::string settings = std::string(SAMARA_DATASETS_DIR) + "/design/paper.toml";
  app.add_option("--runs", runs, "how many runs")->check(CLI::Range(1, 1000));
  app.add_flag("--report", report, "also write the report (figures through gnuplot)");
  app.add_option("--settings", settings, "settings file");
  CLI11_PARSE(app, argc, argv);

  samara::testing::TempDir dir;
  std::vector<double> wall;
  for (int k = 0; k < runs; ++k) {
    std::vector<std::string> args = {"design", settings, "--json", dir.File("design.json"),
                                     "--force"};
    if (report) {
      args.insert(args.end(), {"--report", dir.File("report")});
    }
    rusage before{}, after{};
    getrusage(RUSAGE_CHILDREN, &before);
    const auto t0 = std::chrono::steady_clock::now();
    const samara::testing::CliRun run = samara::testing::RunCli(args, dir);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    getrusage(RUSAGE_CHILDREN, &after);
    if (run.exit_code != 0) {
      std::fprintf(stderr, "bench_design: samara design failed (%d): %s", run.exit_code,
                   run.err.c_str());
      return 1;
    }
    const double cpu = (after.ru_utime.tv_sec - before.ru_utime.tv_sec) +
                       (after.ru_utime.tv_usec - before.ru_utime.tv_usec) * 1e-6 +
                       (after.ru_stime.tv_sec - before.ru_stime.tv_sec) +
                       (after.ru_stime.tv_usec - before.ru_stime.tv_usec) * 1e-6;
    wall.push_back(seconds);
    fmt::print("run {}: wall {:.3f} s, cpu {:.3f} s\n", k + 1, seconds, cpu);
  }
  std::sort(wall.begin(), wall.end());
  fmt::print(
      "samara design{} on {}: wall min {:.3f} s, median {:.3f} s, max {:.3f} s ({} runs; target <= "
      "2 s)\n",
      report ? " --report" : "", settings, wall.front(), wall[wall.size() / 2], wall.back(), runs);
  return 0;
}
