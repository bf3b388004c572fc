// wing_problems OUT_DIR [COUNT [FIRST_SEED]] — writes COUNT random lift/drag
// problems (test/lib/sysid/coverage.h RandomWingProblem: six random wings,
// 29 configurations, the example dataset's noise through the ctcq fit) as
// OUT_DIR/pNNN/{coeffs.csv,geometry.csv,truth.json}: the inputs of
// `samara sysid wing` and of the scipy reference script
// (scipy_lift_drag.py), for the whole-process timing of compare_scipy.sh.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lib/common/csv_writer.h"
#include "lib/common/file_io.h"
#include "test/lib/sysid/coverage.h"

namespace {

void Check(const samara::Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr, "wing_problems: %s\n", status.ToString().c_str());
    std::exit(1);
  }
}

void MakeDir(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "wing_problems: cannot create %s\n", path.c_str());
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: wing_problems OUT_DIR [COUNT [FIRST_SEED]]\n");
    return 2;
  }
  const std::string root = argv[1];
  const int count = argc > 2 ? std::atoi(argv[2]) : 10;
  const std::uint64_t first = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 5000;
  MakeDir(root);
  for (int k = 0; k < count; ++k) {
    const std::uint64_t seed = first + k;
    const samara::sysid::coverage::WingProblem p =
        samara::sysid::coverage::RandomWingProblem(seed);
    if (!p.failure.empty()) {
      std::fprintf(stderr, "wing_problems: seed %llu: %s\n",
                   static_cast<unsigned long long>(seed), p.failure.c_str());
      return 1;
    }
    const std::string dir = fmt::format("{}/p{:03d}", root, k);
    MakeDir(dir);
    samara::CsvWriter geometry({"wing", "r", "chord"},
                               fmt::format("Random wings, seed {}.", seed));
    for (const samara::models::WingGeometry& g : p.wings) {
      for (std::size_t i = 0; i < g.r_m().size(); ++i) {
        geometry.Add(g.name()).Add(g.r_m()[i], 7).Add(g.chord_m()[i], 7);
        geometry.EndRow();
      }
    }
    Check(geometry.WriteFile(dir + "/geometry.csv"));
    samara::CsvWriter coeffs({"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se", "n"},
                             fmt::format("C_T, C_Q by the ctcq fit, seed {}.", seed));
    for (const samara::sysid::ConfigurationCoefficients& c : p.ctcq) {
      coeffs.Add(c.config).Add(c.wing).Add(c.pitch_rad * 180.0 / std::numbers::pi, 7);
      coeffs.Add(c.fit.C_T.value, 7).Add(c.fit.C_T.se, 7).Add(c.fit.C_Q.value, 7);
      coeffs.Add(c.fit.C_Q.se, 7).Add(c.fit.n);
      coeffs.EndRow();
    }
    Check(coeffs.WriteFile(dir + "/coeffs.csv"));
    const nlohmann::json truth = {{"seed", seed},
                                  {"C_L0", p.truth.C_L0},
                                  {"C_L1", p.truth.C_L1},
                                  {"C_D0", p.truth.C_D0},
                                  {"C_D1", p.truth.C_D1}};
    Check(samara::WriteFileAtomically(dir + "/truth.json", truth.dump(2) + "\n"));
  }
  return 0;
}
