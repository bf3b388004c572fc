#include "drivers/ati/common/units.h"

#include <fmt/format.h>

#include <string>

namespace samara::drivers::ati {
namespace {

// Lower case, without the separators people put between unit parts.
std::string Normalize(std::string_view name) {
  std::string out;
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (c == '-' || c == ' ' || c == '*' || c == '.' || c == '_') continue;
    // U+00B7 MIDDLE DOT in UTF-8.
    if (c == 0xC2 && i + 1 < name.size() && static_cast<unsigned char>(name[i + 1]) == 0xB7) {
      ++i;
      continue;
    }
    out.push_back(static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c));
  }
  return out;
}

struct Entry {
  const char* name;
  double factor;
};

Result<double> Lookup(std::string_view name, std::initializer_list<Entry> table,
                      std::string_view kind) {
  const std::string n = Normalize(name);
  for (const auto& e : table) {
    if (n == e.name) return e.factor;
  }
  return InvalidArgumentError(fmt::format("unknown {} unit '{}'", kind, name));
}

constexpr double kNewtonMetresPerLbfFt = kNewtonMetresPerLbfIn * 12.0;

}  // namespace

Result<double> ForceUnitToNewtons(std::string_view name) {
  return Lookup(name,
                {{"n", 1.0},
                 {"lbf", kNewtonsPerLbf},
                 {"lb", kNewtonsPerLbf},
                 {"klbf", 1000.0 * kNewtonsPerLbf},
                 {"klb", 1000.0 * kNewtonsPerLbf},
                 {"kn", 1000.0},
                 {"kg", kStandardGravity},
                 {"kgf", kStandardGravity},
                 {"g", kStandardGravity / 1000.0},
                 {"gf", kStandardGravity / 1000.0}},
                "force");
}

Result<double> TorqueUnitToNewtonMetres(std::string_view name) {
  return Lookup(name,
                {{"nm", 1.0},
                 {"nmm", 0.001},
                 {"lbfin", kNewtonMetresPerLbfIn},
                 {"inlbf", kNewtonMetresPerLbfIn},
                 {"inlb", kNewtonMetresPerLbfIn},
                 {"lbin", kNewtonMetresPerLbfIn},
                 {"lbfft", kNewtonMetresPerLbfFt},
                 {"ftlbf", kNewtonMetresPerLbfFt},
                 {"ftlb", kNewtonMetresPerLbfFt},
                 {"lbft", kNewtonMetresPerLbfFt},
                 {"kgcm", kStandardGravity / 100.0},
                 {"kgfcm", kStandardGravity / 100.0},
                 {"knm", 1000.0}},
                "torque");
}

Result<double> DistanceUnitToMetres(std::string_view name) {
  return Lookup(name,
                {{"m", 1.0},
                 {"mm", 0.001},
                 {"cm", 0.01},
                 {"in", kMetresPerInch},
                 {"ft", 12.0 * kMetresPerInch}},
                "distance");
}

Result<double> AngleUnitToDegrees(std::string_view name) {
  return Lookup(name,
                {{"deg", 1.0},
                 {"degree", 1.0},
                 {"degrees", 1.0},
                 {"rad", 1.0 / kRadiansPerDegree},
                 {"radian", 1.0 / kRadiansPerDegree},
                 {"radians", 1.0 / kRadiansPerDegree}},
                "angle");
}

Result<double> NetFtForceCodeToNewtons(int code) {
  switch (code) {
    case 1:
      return kNewtonsPerLbf;
    case 2:
      return 1.0;
    case 3:
      return 1000.0 * kNewtonsPerLbf;
    case 4:
      return 1000.0;
    case 5:
      return kStandardGravity;
    case 6:
      return kStandardGravity / 1000.0;
  }
  return InvalidArgumentError(fmt::format("unknown Net F/T force unit code {}", code));
}

Result<double> NetFtTorqueCodeToNewtonMetres(int code) {
  switch (code) {
    case 1:
      return kNewtonMetresPerLbfIn;
    case 2:
      return kNewtonMetresPerLbfFt;
    case 3:
      return 1.0;
    case 4:
      return 0.001;
    case 5:
      return kStandardGravity / 100.0;
    case 6:
      return 1000.0;
  }
  return InvalidArgumentError(fmt::format("unknown Net F/T torque unit code {}", code));
}

const char* NetFtForceCodeName(int code) {
  static const char* kNames[] = {"?", "lbf", "N", "klbf", "kN", "kg", "g"};
  return code >= 1 && code <= 6 ? kNames[code] : "?";
}

const char* NetFtTorqueCodeName(int code) {
  static const char* kNames[] = {"?", "lbf-in", "lbf-ft", "N-m", "N-mm", "kg-cm", "kN-m"};
  return code >= 1 && code <= 6 ? kNames[code] : "?";
}

}  // namespace samara::drivers::ati
