// sysid_coverage [--truths N] [--threads T] [--family NAME] — calibration of
// the reported standard errors: N fresh simulated truths per family
// (test/lib/sysid/coverage.h), each fitted once, and per parameter the
// fraction of estimates within 1 and 2 reported SEs of the truth (68 % and
// 95 % when calibrated) and the RMS of (estimate − truth)/SE (1 when
// calibrated). Prints a Markdown table (the README's); a progress line with
// an ETA goes to stderr. Trial k of every family uses seed 1000 + k.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "test/lib/sysid/coverage.h"

namespace {

using namespace samara::sysid::coverage;

struct Family {
  std::string name;
  std::function<Trial(std::uint64_t)> run;
};

std::vector<Family> Families() {
  return {
      {"wing (points -> ctcq -> wing)", [](std::uint64_t s) { return WingTrial(s); }},
      {"wing, without C_T_se/C_Q_se", [](std::uint64_t s) {
         WingTrialOptions o;
         o.use_ctcq_se = false;
         return WingTrial(s, o);
       }},
      {"wing, pooled s^2 (before)", [](std::uint64_t s) {
         WingTrialOptions o;
         o.use_ctcq_se = false;
         o.fit.covariance = samara::sysid::LiftDragCovariance::kPooled;
         return WingTrial(s, o);
       }},
      {"motor", [](std::uint64_t s) { return MotorTrial(s); }},
      {"tare", [](std::uint64_t s) { return TareTrial(s); }},
      {"prop --motor, thrust", [](std::uint64_t s) { return PropMotorTrial(s, false); }},
      {"prop --motor, thrust + omega", [](std::uint64_t s) { return PropMotorTrial(s, true); }},
      {"prop, omega + thrust + torque", [](std::uint64_t s) { return PropDatabaseTrial(s); }},
      {"prop, omega + thrust", [](std::uint64_t s) { return PropDatabaseTrial(s, false); }},
  };
}

std::vector<Trial> RunFamily(const Family& family, int truths, int threads) {
  std::vector<Trial> trials(truths);
  std::atomic<int> next{0}, done{0};
  std::atomic<double> last_print{-1.0};
  const auto start = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (int k; (k = next++) < truths;) {
      trials[k] = family.run(1000 + k);
      const int d = ++done;
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // A progress line with an ETA, refreshed at most five times a second.
      if (elapsed - last_print.load() >= 0.2 || d == truths) {
        last_print = elapsed;
        std::fprintf(stderr, "\r%s: %d/%d truths, ETA %.0f s   ", family.name.c_str(), d,
                     truths, elapsed / d * (truths - d));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  std::fprintf(stderr, "\n");
  return trials;
}

}  // namespace

int main(int argc, char** argv) {
  int truths = 200, threads = 2;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--truths") {
      truths = std::atoi(argv[i + 1]);
    } else if (flag == "--threads") {
      threads = std::atoi(argv[i + 1]);
    } else if (flag == "--family") {
      only = argv[i + 1];
    } else {
      std::fprintf(stderr, "usage: sysid_coverage [--truths N] [--threads T] [--family NAME]\n");
      return 2;
    }
  }
  fmt::print("| family | parameter | truths | within 1 SE (%) | within 2 SE (%) | RMS z | mean z |\n");
  fmt::print("| --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
  for (const Family& family : Families()) {
    if (!only.empty() && family.name.find(only) == std::string::npos) continue;
    const Coverage c = Tally(RunFamily(family, truths, threads));
    for (const CoverageRow& r : c.rows) {
      fmt::print("| {} | {} | {} | {:.1f} | {:.1f} | {:.2f} | {:+.2f} |\n", family.name, r.parameter,
                 r.parameter == "all" ? c.trials - c.refused : r.n, 100.0 * r.within_1se,
                 100.0 * r.within_2se, r.rms_z, r.mean_z);
    }
    if (c.refused > 0) {
      fmt::print("| {} | refused (not identified) | {} | | | | |\n", family.name, c.refused);
      for (std::size_t i = 0; i < c.failures.size() && i < 3; ++i) {
        std::fprintf(stderr, "  refused: %s\n", c.failures[i].c_str());
      }
    }
  }
  return 0;
}
