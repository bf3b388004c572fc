// The CalFileVersion 1.0 path of the .cal parser (Axis rows with a scale,
// BasicTransform, slopes, thermistor — no UserAxis rows), structure-aware:
// the input picks the units, the order of the rows and every number (plain,
// exponent, signed, hostile: nan, inf, 1e308, denormals, junk), so the
// mutations reach ATIDAQ's construction instead of the XML reader.
//
// Beyond cal_invariants.h, an accepted file must give
//  - ATIDAQ's BasicMatrix exactly: each Axis value divided by its scale;
//  - with a zero BasicTransform, the working matrix = BasicMatrix in SI;
//  - the same matrix again from the file rewritten as 1.1 with its UserAxis
//    rows printed from that matrix (and the check calls them agreeing), and
//    within rounding from those UserAxis rows alone.
#include <fuzzer/FuzzedDataProvider.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/ati/daq/calibration.h"
#include "test/fuzz/ati/cal_invariants.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::drivers::ati::Calibration;
using samara::drivers::ati::kAxisNames;
using samara::drivers::ati::Matrix6d;
using samara::drivers::ati::ParseCalibration;

std::string Printf(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string Number(FuzzedDataProvider& in) {
  static const char* const kHostile[] = {
      "nan",      "NaN",    "inf", "-inf", "1e308", "-1e308", "1e309",
      "4.9e-324", "1e-320", "0",   "-0",   "+2.5",  "",       " ",
      "1.5.2",    "0x10",   "1,5", "1e",   "--1",   "1e-300", "2.2250738585072014e-308",
      "+-0.30752", "-+1",   "++1", "+",    "+.5"};
  switch (in.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return kHostile[in.ConsumeIntegralInRange<size_t>(0, std::size(kHostile) - 1)];
    case 1:
      return Printf("%.17g", in.ConsumeFloatingPoint<double>());
    case 2:
      return Printf("%.5e", in.ConsumeFloatingPointInRange<double>(-1e6, 1e6));
    case 3:
      return std::to_string(in.ConsumeIntegralInRange<int>(-100000, 100000));
    case 4: {
      // Printable junk, sometimes with spaces (which split a values list).
      std::string s = in.ConsumeRandomLengthString(12);
      for (char& c : s) c = static_cast<char>(0x20 + static_cast<unsigned char>(c) % 0x5f);
      return s;
    }
    default:
      return Printf("%.5f", in.ConsumeFloatingPointInRange<double>(-50.0, 50.0));
  }
}

std::string Pick(FuzzedDataProvider& in, std::initializer_list<const char*> choices) {
  if (in.ConsumeIntegralInRange<int>(0, 15) == 0) return in.ConsumeRandomLengthString(8);
  const size_t i = in.ConsumeIntegralInRange<size_t>(0, choices.size() - 1);
  return *(choices.begin() + i);
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
  return out;
}

// The numbers of a whitespace-separated list as the file states them, each
// taken whole by from_chars (one leading '+' allowed, before a digit or
// '.': "+-0.3" is not a number); nullopt when not six finite ones.
std::optional<std::array<double, 6>> SixOf(const std::string& list) {
  std::array<double, 6> out{};
  size_t n = 0, at = 0;
  while (true) {
    while (at < list.size() &&
           (list[at] == ' ' || list[at] == '\t' || list[at] == '\n' || list[at] == '\r'))
      ++at;
    if (at == list.size()) break;
    size_t end = at;
    while (end < list.size() && list[end] != ' ' && list[end] != '\t' && list[end] != '\n' &&
           list[end] != '\r')
      ++end;
    std::string_view token(list.data() + at, end - at);
    if (token.front() == '+') {
      token.remove_prefix(1);
      if (token.empty() || !(token.front() == '.' || (token.front() >= '0' && token.front() <= '9')))
        return std::nullopt;
    }
    double v = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (n == 6 || ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(v)) {
      return std::nullopt;
    }
    out[n++] = v;
    at = end;
  }
  if (n != 6) return std::nullopt;
  return out;
}

struct Rows {
  std::array<std::string, 6> values, scale, max;
  std::array<bool, 6> has_scale{};
};

std::string Header(const std::string& version, const std::string& force, const std::string& torque,
                   const std::string& dist, const std::string& angle) {
  std::string s = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<FTSensor Serial=\"FT10001\" ";
  s += "BodyStyle=\"Nano17\" Family=\"DAQ\" NumGages=\"6\" CalFileVersion=\"" + version + "\">\n";
  s += "<Calibration PartNumber=\"SI-12-0.12\" CalDate=\"6/14/2011\" ForceUnits=\"" +
       Escape(force) + "\" TorqueUnits=\"" + Escape(torque) + "\" DistUnits=\"" + Escape(dist) +
       "\"";
  if (!angle.empty()) s += " AngleUnits=\"" + Escape(angle) + "\"";
  s += " OutputRange=\"20\" HWTempComp=\"True\" GainMultiplier=\"1\">\n";
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const std::string force = Pick(in, {"N", "lbf", "kgf", "klbf", "kN", "g"});
  const std::string torque = Pick(in, {"N-mm", "N-m", "lbf-in", "lbf-ft", "kgf-cm", "kN-m"});
  const std::string dist = Pick(in, {"mm", "m", "in", "cm", "ft"});
  const std::string angle = in.ConsumeBool() ? "" : Pick(in, {"degrees", "radians", "deg"});
  std::array<int, 6> order = {0, 1, 2, 3, 4, 5};
  for (int i = 5; i > 0; --i) std::swap(order[i], order[in.ConsumeIntegralInRange<int>(0, i)]);

  Rows rows;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) rows.values[i] += (j ? " " : "") + Number(in);
    rows.has_scale[i] = in.ConsumeIntegralInRange<int>(0, 7) != 0;
    rows.scale[i] = Number(in);
    rows.max[i] = Number(in);
  }
  const bool zero_transform = in.ConsumeBool();
  std::array<std::string, 6> transform;
  for (auto& t : transform) t = zero_transform ? "0" : Number(in);
  const bool bias = in.ConsumeBool(), gain = in.ConsumeBool(), thermistor = in.ConsumeBool();
  std::string bias_values, gain_values;
  for (int j = 0; j < 6; ++j) bias_values += (j ? " " : "") + Number(in);
  for (int j = 0; j < 6; ++j) gain_values += (j ? " " : "") + Number(in);
  const std::string thermistor_value = Number(in);

  auto axis_rows = [&] {
    std::string s;
    for (int k : order) {
      s += std::string("<Axis Name=\"") + kAxisNames[k] + "\" values=\"" + Escape(rows.values[k]) +
           "\" max=\"" + Escape(rows.max[k]) + "\"";
      if (rows.has_scale[k]) s += " scale=\"" + Escape(rows.scale[k]) + "\"";
      s += "/>\n";
    }
    return s;
  };
  auto tail = [&] {
    const char* keys[6] = {"Dx", "Dy", "Dz", "Rx", "Ry", "Rz"};
    std::string s = "<BasicTransform";
    for (int i = 0; i < 6; ++i)
      s += std::string(" ") + keys[i] + "=\"" + Escape(transform[i]) + "\"";
    s += "/>\n";
    if (bias) s += "<BiasSlope values=\"" + Escape(bias_values) + "\"/>\n";
    if (gain) s += "<GainSlope values=\"" + Escape(gain_values) + "\"/>\n";
    if (thermistor) s += "<Thermistor value=\"" + Escape(thermistor_value) + "\"/>\n";
    return s;
  };
  const std::string footer = "</Calibration>\n</FTSensor>\n";
  const std::string v10 = Header("1.0", force, torque, dist, angle) + axis_rows() + tail() + footer;

  // FUZZ_PRINT=1 fuzz_ati_cal_v10 FILE shows the file an input makes.
  static const bool print = std::getenv("FUZZ_PRINT") != nullptr;
  if (print) std::fprintf(stderr, "%s", v10.c_str());
  samara::Result<Calibration> cal = ParseCalibration(v10, "fuzz.cal");
  if (!cal.ok()) {
    FUZZ_CHECK(cal.status().message().rfind("fuzz.cal:", 0) == 0);
    return 0;
  }
  samara::fuzz::CheckCalibration(*cal);
  FUZZ_CHECK(cal->cal_file_version == "1.0");
  FUZZ_CHECK(cal->matrix_source == "Axis" && cal->basic_matrix && !cal->user_axis);

  // ATIDAQ's BasicMatrix: values ÷ scale (1 when absent), row by name.
  const std::array<double, 6> to_si = {
      cal->newtons_per_force_unit,        cal->newtons_per_force_unit,
      cal->newtons_per_force_unit,        cal->newton_metres_per_torque_unit,
      cal->newton_metres_per_torque_unit, cal->newton_metres_per_torque_unit};
  for (int i = 0; i < 6; ++i) {
    const auto values = SixOf(rows.values[i]);
    FUZZ_CHECK(values.has_value());
    double scale = 1.0;
    if (rows.has_scale[i]) {
      const auto s = SixOf(rows.scale[i] + " 1 1 1 1 1");
      FUZZ_CHECK(s.has_value() && (*s)[0] != 0.0);
      scale = (*s)[0];
    }
    for (int j = 0; j < 6; ++j) {
      FUZZ_CHECK((*cal->basic_matrix)(i, j) == (*values)[j] / scale);
      if (zero_transform) FUZZ_CHECK(cal->matrix(i, j) == (*values)[j] / scale * to_si[i]);
    }
  }

  // Rewritten as 1.1: the same Axis rows and UserAxis rows printed (exactly,
  // %.17g) from the working matrix in file units.
  std::string user_rows;
  for (int i = 0; i < 6; ++i) {
    user_rows += std::string("<UserAxis Name=\"") + kAxisNames[i] + "\" values=\"";
    for (int j = 0; j < 6; ++j)
      user_rows += (j ? " " : "") + Printf("%.17g", cal->matrix_file_units(i, j));
    user_rows += "\"/>\n";
  }
  const std::string v11 =
      Header("1.1", force, torque, dist, angle) + axis_rows() + tail() + user_rows + footer;
  samara::Result<Calibration> again = ParseCalibration(v11, "fuzz11.cal");
  FUZZ_CHECK(again.ok());
  samara::fuzz::CheckCalibration(*again);
  FUZZ_CHECK(again->matrix == cal->matrix);
  FUZZ_CHECK(again->user_axis_check && again->user_axis_check->agrees);

  const std::string user_only =
      Header("1.1", force, torque, dist, angle) + tail() + user_rows + footer;
  samara::Result<Calibration> user = ParseCalibration(user_only, "fuzz_user.cal");
  FUZZ_CHECK(user.ok());
  samara::fuzz::CheckCalibration(*user);
  FUZZ_CHECK(user->matrix_source == "UserAxis");
  const double scale = cal->matrix.cwiseAbs().maxCoeff();
  // (M ÷ unit) × unit is M within an ulp, or a denormal's ulp.
  FUZZ_CHECK((user->matrix - cal->matrix).cwiseAbs().maxCoeff() <= 1e-15 * scale + 1e-300);
  return 0;
}
