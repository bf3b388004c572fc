#include "drivers/ati_daq/calibration.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "drivers/ati_daq/units.h"
#include "drivers/ati_daq/xml.h"

namespace samara::drivers::ati {
namespace {

class Where {
 public:
  explicit Where(std::string_view source) : source_(source) {}
  Status Error(const XmlElement& el, std::string_view what) const {
    return InvalidArgumentError(fmt::format("{}:{}:{}: <{}>: {}", source_, el.line, el.column,
                                            el.name, what));
  }

 private:
  std::string_view source_;
};

Result<double> ParseDouble(std::string_view text) {
  text = TrimXmlSpace(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v)) {
    return InvalidArgumentError(fmt::format("'{}' is not a finite number", text));
  }
  return v;
}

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

Result<std::array<double, 6>> SixNumbers(const XmlElement& el, std::string_view key,
                                         const Where& w) {
  auto s = RequiredAttribute(el, key, w);
  if (!s.ok()) return s.status();
  std::array<double, 6> out{};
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
    auto v = ParseDouble(rest.substr(0, end));
    if (!v.ok()) {
      return w.Error(el, fmt::format("attribute '{}', number {}: {}", key, n + 1, v.status().message()));
    }
    out[n++] = *v;
    rest.remove_prefix(end);
  }
  if (n != 6) return w.Error(el, fmt::format("attribute '{}' has {} numbers, expected 6", key, n));
  return out;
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
    if (root.Attribute("NumGages") != nullptr) {
      auto g = NumberAttribute(root, "NumGages", w);
      if (!g.ok()) return g.status();
      if (*g != 6) {
        return w.Error(root, fmt::format("NumGages={} (only six-gauge transducers are supported)", *g));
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
  double deg_per_angle_unit = 1.0;
  if (cal.angle_units == "radians" || cal.angle_units == "rad") {
    deg_per_angle_unit = 180.0 / std::numbers::pi;
  } else if (cal.angle_units != "degrees" && cal.angle_units != "deg") {
    return w.Error(*c, fmt::format("unknown AngleUnits '{}'", cal.angle_units));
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

  std::array<const XmlElement*, 6> rows{};
  int axis_count = 0;
  bool have_basic = false;
  for (const auto& el : c->children) {
    if (el.name == "UserAxis") {
      auto name = RequiredAttribute(el, "Name", w);
      if (!name.ok()) return name.status();
      int index = -1;
      for (int i = 0; i < 6; ++i) {
        if (*name == kAxisNames[i]) index = i;
      }
      if (index < 0) return w.Error(el, fmt::format("unknown axis Name '{}' (Fx..Tz)", *name));
      if (rows[index] != nullptr) {
        return w.Error(el, fmt::format("axis {} appears twice (first at line {})", *name,
                                       rows[index]->line));
      }
      rows[index] = &el;
    } else if (el.name == "Axis") {
      ++axis_count;
    } else if (el.name == "BasicTransform") {
      const char* keys[6] = {"Dx", "Dy", "Dz", "Rx", "Ry", "Rz"};
      for (int i = 0; i < 6; ++i) {
        auto v = NumberAttribute(el, keys[i], w);
        if (!v.ok()) return v.status();
        if (i < 3) {
          cal.basic_transform.displacement_m[i] = *v * cal.metres_per_dist_unit;
        } else {
          cal.basic_transform.rotation_deg[i - 3] = *v * deg_per_angle_unit;
        }
      }
      have_basic = true;
    } else if (el.name == "BiasSlope" || el.name == "GainSlope") {
      auto v = SixNumbers(el, "values", w);
      if (!v.ok()) return v.status();
      (el.name == "BiasSlope" ? cal.bias_slope : cal.gain_slope) = *v;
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
  (void)have_basic;
  if (axis_count != 0 && axis_count != 6) {
    return w.Error(*c, fmt::format("{} <Axis> rows, expected 6", axis_count));
  }
  for (int i = 0; i < 6; ++i) {
    if (rows[i] == nullptr) return w.Error(*c, fmt::format("no <UserAxis Name=\"{}\">", kAxisNames[i]));
    auto values = SixNumbers(*rows[i], "values", w);
    if (!values.ok()) return values.status();
    const double to_si = i < 3 ? cal.newtons_per_force_unit : cal.newton_metres_per_torque_unit;
    for (int j = 0; j < 6; ++j) {
      cal.matrix_file_units(i, j) = (*values)[j];
      cal.matrix(i, j) = (*values)[j] * to_si;
    }
    if (rows[i]->Attribute("max") != nullptr) {
      auto m = NumberAttribute(*rows[i], "max", w);
      if (!m.ok()) return m.status();
      cal.max_si[i] = *m * to_si;
    }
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

}  // namespace samara::drivers::ati
