// Monte-Carlo helpers shared by the lib/sysid tests.
#pragma once

#include <cmath>
#include <vector>

namespace samara::sysid::testing_util {

struct Spread {
  double mean = 0.0;
  double sd = 0.0;
};

inline Spread SpreadOf(const std::vector<double>& x) {
  Spread s;
  for (double v : x) s.mean += v;
  s.mean /= x.size();
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / (x.size() - 1));
  return s;
}

inline double Mean(const std::vector<double>& x) { return SpreadOf(x).mean; }

}  // namespace samara::sysid::testing_util
