#include "drivers/power_module/transducer_settings.h"

#include <fmt/format.h>

#include "drivers/common/toml_settings.h"

namespace samara::power_module {

Result<CurrentTransducer> CurrentTransducerFromToml(const toml::table& table,
                                                    std::string_view device) {
  const std::string source = table.source().path ? *table.source().path : std::string("settings");
  SAMARA_RETURN_IF_ERROR(
      drivers::CheckKeys(table, source, std::string(device),
                         {"preset", "sensitivity_V_per_A", "offset_V", "range_A"}));
  const drivers::SettingsReader r(table, source, std::string(device));
  Result<std::string> preset = r.String("preset", "lem_ghs_10_sme");
  if (!preset.ok()) return preset.status();
  CurrentTransducer t;
  if (*preset == "lem_ghs_10_sme") {
    t = LemGhs10Sme();
  } else if (*preset == "acs712_05b") {
    t = Acs712_05B();
  } else if (*preset == "acs712_20a") {
    t = Acs712_20A();
  } else if (*preset == "acs712_30a") {
    t = Acs712_30A();
  } else {
    return InvalidArgumentError(fmt::format(
        "{}: preset '{}' is none of lem_ghs_10_sme, acs712_05b, acs712_20a, acs712_30a", device,
        *preset));
  }
  Result<double> sensitivity = r.Double("sensitivity_V_per_A", t.sensitivity_V_per_A);
  if (!sensitivity.ok()) return sensitivity.status();
  Result<double> offset = r.Double("offset_V", t.offset_V);
  if (!offset.ok()) return offset.status();
  Result<double> range = r.Double("range_A", t.range_A);
  if (!range.ok()) return range.status();
  t.sensitivity_V_per_A = *sensitivity;
  t.offset_V = *offset;
  t.range_A = *range;
  Status valid = t.Validate();
  if (!valid.ok()) return Status(valid.code(), fmt::format("{}: {}", device, valid.message()));
  return t;
}

}  // namespace samara::power_module
