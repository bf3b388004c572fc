#include "drivers/ati/daq/calibration.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "drivers/ati/common/units.h"
#include "drivers/ati/common/xml.h"

namespace samara::drivers::ati {
namespace {

class Where {
 public:
  explicit Where(std::string_view source) : source_(source) {}
  Status Error(const XmlElement& el, std::string_view what) const {
    return InvalidArgumentError(
        fmt::format("{}:{}:{}: <{}>: {}", source_, el.line, el.column, el.name, what));
  }

 private:
  std::string_view source_;
};

Result<double> ParseDouble(std::string_view text) { return ParseXmlNumber(text); }

Result<std::string> RequiredAttribute(const XmlElement& el, std::string_view key, const Where& w) {
  const std::string* v = el.Attribute(key);
  if (v == nullptr) return w.Error(el, fmt::format("missing attribute '{}'", key));
  return *v;
}

Result<double> NumberAttribute(const XmlElement& el, std::string_view key, const Where& w) {
  auto s = RequiredAttribute(el, key, w);
  if (!s.ok()) return s.status();
  auto v = ParseDouble(*s);
  if (!v.ok()) return w.Error(el, fmt::format("attribute '{}': {}", key, v.status().message()));
  return *v;
}

Result<bool> OptionalBool(const XmlElement& el, std::string_view key, bool fallback,
                          const Where& w) {
  const std::string* v = el.Attribute(key);
  if (v == nullptr) return fallback;
  std::string_view t = TrimXmlSpace(*v);
  if (t == "True" || t == "true" || t == "1") return true;
  if (t == "False" || t == "false" || t == "0") return false;
  return w.Error(el, fmt::format("attribute '{}': '{}' is not True/False", key, t));
}

// Six numbers and, for each, how many decimals it was printed with (a
// negative count for exponent notation: then the tolerance is relative).
struct SixValues {
  std::array<double, 6> v{};
  std::array<int, 6> decimals{};
};

int PrintedDecimals(std::string_view token) {
  if (token.find_first_of("eE") != std::string_view::npos) return -1;
  const size_t dot = token.find('.');
  return dot == std::string_view::npos ? 0 : static_cast<int>(token.size() - dot - 1);
}

Result<SixValues> SixNumbers(const XmlElement& el, std::string_view key, const Where& w) {
  auto s = RequiredAttribute(el, key, w);
  if (!s.ok()) return s.status();
  SixValues out;
  std::string_view rest = *s;
  int n = 0;
  for (;;) {
    rest = TrimXmlSpace(rest);
    if (rest.empty()) break;
    size_t end = 0;
    while (end < rest.size() && rest[end] != ' ' && rest[end] != '\t' && rest[end] != '\n' &&
           rest[end] != '\r') {
      ++end;
    }
    if (n == 6) return w.Error(el, fmt::format("attribute '{}' has more than 6 numbers", key));
    const std::string_view token = rest.substr(0, end);
    auto v = ParseDouble(token);
    if (!v.ok()) {
      return w.Error(
          el, fmt::format("attribute '{}', number {}: {}", key, n + 1, v.status().message()));
    }
    out.v[n] = *v;
    out.decimals[n] = PrintedDecimals(TrimXmlSpace(token));
    ++n;
    rest.remove_prefix(end);
  }
  if (n != 6) return w.Error(el, fmt::format("attribute '{}' has {} numbers, expected 6", key, n));
  return out;
}

Result<double> OptionalNumber(const XmlElement& el, std::string_view key, double fallback,
                              const Where& w) {
  if (el.Attribute(key) == nullptr) return fallback;
  return NumberAttribute(el, key, w);
}

// Finite but absurd values are refused (issue 8 §2). ATI's largest
// transducers (Omega331: 40 kN on a ±10 V DAQ) need a few thousand N per
// volt and are rated tens of kN; these bounds leave a factor of 250 above
// them, and within them no reading of the DAQ's range overflows a force.
// Found by test/fuzz/ati/fuzz_ati_cal_v10.cc: an Axis row of 1e308 made
// every force infinite.
constexpr double kMaxPerVolt = 1e6;    // N/V or N·m/V, any element of the working matrix
constexpr double kMaxRatedLoad = 1e7;  // N or N·m, any row's max

Status CheckRatedLoad(double max_si, int row, const XmlElement& el, const Where& w) {
  if (std::abs(max_si) <= kMaxRatedLoad) return Status::Ok();
  return w.Error(el, fmt::format("attribute 'max': a rated load of {:.3g} {} is beyond ±{:.0e} {}",
                                 max_si, row < 3 ? "N" : "N·m", kMaxRatedLoad,
                                 row < 3 ? "N" : "N·m"));
}

// The six rows of one kind (<Axis> or <UserAxis>), placed by Name.
struct Rows {
  std::array<const XmlElement*, 6> el{};
  int count = 0;
};

Status CollectRow(const XmlElement& row, Rows* rows, const Where& w) {
  auto name = RequiredAttribute(row, "Name", w);
  if (!name.ok()) return name.status();
  int index = -1;
  for (int i = 0; i < 6; ++i) {
    if (*name == kAxisNames[i]) index = i;
  }
  if (index < 0) return w.Error(row, fmt::format("unknown axis Name '{}' (Fx..Tz)", *name));
  if (rows->el[index] != nullptr) {
    return w.Error(
        row, fmt::format("axis {} appears twice (first at line {})", *name, rows->el[index]->line));
  }
  rows->el[index] = &row;
  ++rows->count;
  return Status::Ok();
}

Status RequireAllRows(const Rows& rows, const XmlElement& parent, std::string_view kind,
                      const Where& w) {
  for (int i = 0; i < 6; ++i) {
    if (rows.el[i] == nullptr) {
      return w.Error(parent, fmt::format("no <{} Name=\"{}\">", kind, kAxisNames[i]));
    }
  }
  return Status::Ok();
}

}  // namespace

Result<Calibration> ParseCalibration(std::string_view text, std::string_view source) {
  auto doc = ParseXml(text, source);
  if (!doc.ok()) return doc.status();
  const Where w(source);
  const XmlElement& root = *doc;
  if (root.name != "FTSensor") return w.Error(root, "root element must be <FTSensor>");
  Calibration cal;
  {
    auto serial = RequiredAttribute(root, "Serial", w);
    if (!serial.ok()) return serial.status();
    cal.serial = *serial;
    if (const auto* v = root.Attribute("BodyStyle")) cal.body_style = *v;
    if (const auto* v = root.Attribute("Family")) cal.family = *v;
    if (const auto* v = root.Attribute("CalFileVersion"))
      cal.cal_file_version = std::string(TrimXmlSpace(*v));
    if (root.Attribute("NumGages") != nullptr) {
      auto g = NumberAttribute(root, "NumGages", w);
      if (!g.ok()) return g.status();
      if (*g != 6) {
        return w.Error(root,
                       fmt::format("NumGages={} (only six-gauge transducers are supported)", *g));
      }
    }
  }
  const XmlElement* c = root.Child("Calibration");
  if (c == nullptr) return w.Error(root, "no <Calibration> element");
  for (const auto& child : root.children) {
    if (child.name == "Calibration" && &child != c) {
      return w.Error(child, "more than one <Calibration> (pick one calibration per file)");
    }
  }
  if (const auto* v = c->Attribute("PartNumber")) cal.part_number = *v;
  if (const auto* v = c->Attribute("CalDate")) cal.cal_date = *v;
  if (const auto* v = c->Attribute("OutputMode")) cal.output_mode = *v;
  {
    auto fu = RequiredAttribute(*c, "ForceUnits", w);
    if (!fu.ok()) return fu.status();
    auto tu = RequiredAttribute(*c, "TorqueUnits", w);
    if (!tu.ok()) return tu.status();
    auto du = RequiredAttribute(*c, "DistUnits", w);
    if (!du.ok()) return du.status();
    cal.force_units = *fu;
    cal.torque_units = *tu;
    cal.dist_units = *du;
    auto f = ForceUnitToNewtons(*fu);
    if (!f.ok()) return w.Error(*c, f.status().message());
    auto t = TorqueUnitToNewtonMetres(*tu);
    if (!t.ok()) return w.Error(*c, t.status().message());
    auto d = DistanceUnitToMetres(*du);
    if (!d.ok()) return w.Error(*c, d.status().message());
    cal.newtons_per_force_unit = *f;
    cal.newton_metres_per_torque_unit = *t;
    cal.metres_per_dist_unit = *d;
  }
  if (const auto* v = c->Attribute("AngleUnits")) cal.angle_units = *v;
  {
    auto a = AngleUnitToDegrees(cal.angle_units);
    if (!a.ok()) return w.Error(*c, a.status().message());
    cal.degrees_per_angle_unit = *a;
  }
  if (c->Attribute("OutputRange") != nullptr) {
    auto r = NumberAttribute(*c, "OutputRange", w);
    if (!r.ok()) return r.status();
    cal.output_range_V = *r;
  }
  if (c->Attribute("GainMultiplier") != nullptr) {
    auto g = NumberAttribute(*c, "GainMultiplier", w);
    if (!g.ok()) return g.status();
    cal.gain_multiplier = *g;
  }
  {
    auto b = OptionalBool(*c, "HWTempComp", false, w);
    if (!b.ok()) return b.status();
    cal.hw_temp_comp = *b;
    b = OptionalBool(*c, "CableLossDetection", false, w);
    if (!b.ok()) return b.status();
    cal.cable_loss_detection = *b;
    b = OptionalBool(*c, "OutputBipolar", true, w);
    if (!b.ok()) return b.status();
    cal.output_bipolar = *b;
  }

  Rows axis, user;
  for (const auto& el : c->children) {
    if (el.name == "Axis") {
      SAMARA_RETURN_IF_ERROR(CollectRow(el, &axis, w));
    } else if (el.name == "UserAxis") {
      SAMARA_RETURN_IF_ERROR(CollectRow(el, &user, w));
    } else if (el.name == "BasicTransform") {
      // ATIDAQ reads each of the six with the default 0.
      const char* keys[6] = {"Dx", "Dy", "Dz", "Rx", "Ry", "Rz"};
      for (int i = 0; i < 6; ++i) {
        auto v = OptionalNumber(el, keys[i], 0.0, w);
        if (!v.ok()) return v.status();
        if (i < 3) {
          cal.basic_transform.displacement_m[i] = *v * cal.metres_per_dist_unit;
        } else {
          cal.basic_transform.rotation_deg[i - 3] = *v * cal.degrees_per_angle_unit;
        }
      }
    } else if (el.name == "BiasSlope" || el.name == "GainSlope") {
      auto v = SixNumbers(el, "values", w);
      if (!v.ok()) return v.status();
      (el.name == "BiasSlope" ? cal.bias_slope : cal.gain_slope) = v->v;
    } else if (el.name == "Thermistor") {
      const std::string* attr = el.Attribute("value");
      if (attr == nullptr) attr = el.Attribute("values");
      auto v = ParseDouble(attr != nullptr ? std::string_view(*attr) : std::string_view(el.text));
      if (!v.ok()) return w.Error(el, "thermistor value: " + v.status().message());
      cal.thermistor = *v;
    }
    // Other elements (vendor additions) are ignored: they do not change the
    // matrix, and refusing them would reject newer files needlessly.
  }
  if (axis.count == 0 && user.count == 0) {
    return w.Error(*c, "no <Axis> rows (nor <UserAxis>): the file holds no calibration matrix");
  }

  const std::array<double, 6> to_si = {
      cal.newtons_per_force_unit,        cal.newtons_per_force_unit,
      cal.newtons_per_force_unit,        cal.newton_metres_per_torque_unit,
      cal.newton_metres_per_torque_unit, cal.newton_metres_per_torque_unit};
  std::array<SixValues, 6> printed{};
  if (user.count != 0) {
    Matrix6d u;
    // The rows there are first, so that a bad number is named before a
    // missing row.
    for (int i = 0; i < 6; ++i) {
      if (user.el[i] == nullptr) continue;
      auto values = SixNumbers(*user.el[i], "values", w);
      if (!values.ok()) return values.status();
      printed[i] = *values;
      for (int j = 0; j < 6; ++j) u(i, j) = values->v[j];
      auto m = OptionalNumber(*user.el[i], "max", 0.0, w);
      if (!m.ok()) return m.status();
      cal.max_si[i] = *m * to_si[i];
      SAMARA_RETURN_IF_ERROR(CheckRatedLoad(cal.max_si[i], i, *user.el[i], w));
    }
    SAMARA_RETURN_IF_ERROR(RequireAllRows(user, *c, "UserAxis", w));
    cal.user_axis = u;
  }
  if (axis.count != 0) {
    // ATIDAQ: BasicMatrix = values / scale (scale defaults to 1), then
    // working matrix = TTM(BasicTransform) · BasicMatrix. Done in SI, which
    // is the same: TTM's distance factor TorqueConv/(ForceConv·DistConv)
    // is what turns the file's distance × force into its torque unit.
    Matrix6d basic;
    for (int i = 0; i < 6; ++i) {
      if (axis.el[i] == nullptr) continue;
      auto values = SixNumbers(*axis.el[i], "values", w);
      if (!values.ok()) return values.status();
      auto scale = OptionalNumber(*axis.el[i], "scale", 1.0, w);
      if (!scale.ok()) return scale.status();
      if (*scale == 0.0) return w.Error(*axis.el[i], "attribute 'scale' is 0");
      for (int j = 0; j < 6; ++j) basic(i, j) = values->v[j] / *scale;
      auto m = OptionalNumber(*axis.el[i], "max", 0.0, w);
      if (!m.ok()) return m.status();
      cal.max_si[i] = *m * to_si[i];
      SAMARA_RETURN_IF_ERROR(CheckRatedLoad(cal.max_si[i], i, *axis.el[i], w));
    }
    SAMARA_RETURN_IF_ERROR(RequireAllRows(axis, *c, "Axis", w));
    cal.basic_matrix = basic;
    Matrix6d basic_si;
    for (int i = 0; i < 6; ++i) basic_si.row(i) = basic.row(i) * to_si[i];
    cal.matrix = ToolTransformMatrix(cal.basic_transform) * basic_si;
    cal.matrix_source = "Axis";
  } else {
    for (int i = 0; i < 6; ++i) cal.matrix.row(i) = cal.user_axis->row(i) * to_si[i];
    cal.matrix_source = "UserAxis";
  }
  for (int i = 0; i < 6; ++i) cal.matrix_file_units.row(i) = cal.matrix.row(i) / to_si[i];
  if (!cal.matrix.allFinite()) return w.Error(*c, "the calibration matrix is not finite");
  {
    Eigen::Index row = 0, gauge = 0;
    const double largest = cal.matrix.cwiseAbs().maxCoeff(&row, &gauge);
    if (largest > kMaxPerVolt) {
      const XmlElement& el = cal.matrix_source == "Axis" ? *axis.el[row] : *user.el[row];
      return w.Error(el, fmt::format("row {}, gauge {}: {:.3g} {} per volt is beyond ±{:.0e} (no "
                                     "transducer is that insensitive; check the units and the scale)",
                                     kAxisNames[row], gauge + 1, cal.matrix(row, gauge),
                                     row < 3 ? "N" : "N·m", kMaxPerVolt));
    }
  }

  if (cal.basic_matrix && cal.user_axis) {
    UserAxisCheck check;
    const double scale = cal.matrix_file_units.cwiseAbs().maxCoeff();
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        const double printed_value = printed[i].v[j];
        const int d = printed[i].decimals[j];
        // Half a unit of the last printed digit (relative for exponents).
        const double digit = d >= 0 ? 0.5 * std::pow(10.0, -d) : 0.5e-6 * std::abs(printed_value);
        const double tolerance = digit + 1e-6 * scale;
        const double diff = std::abs(printed_value - cal.matrix_file_units(i, j));
        const double ratio = diff / tolerance;
        if (ratio > check.worst_ratio) {
          check.worst_ratio = ratio;
          check.row = i;
          check.gauge = j;
          check.tolerance = tolerance;
        }
        check.max_abs_diff = std::max(check.max_abs_diff, diff);
      }
    }
    check.agrees = check.worst_ratio <= 1.0;
    cal.user_axis_check = check;
  }
  return cal;
}

Result<Calibration> LoadCalibrationFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(fmt::format("{}: cannot open calibration file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return DataLossError(fmt::format("{}: read error", path));
  return ParseCalibration(ss.str(), path);
}

Vector6d Calibration::Compensate(const Vector6d& gauge_V, double thermistor_V) const {
  const double dt = thermistor_V - thermistor.value_or(0.0);
  Vector6d out;
  for (int i = 0; i < 6; ++i) {
    const double bs = bias_slope ? (*bias_slope)[i] : 0.0;
    const double gs = gain_slope ? (*gain_slope)[i] : 0.0;
    out[i] = (gauge_V[i] + bs * dt) / (1.0 - gs * dt);
  }
  return out;
}

}  // namespace samara::drivers::ati
