// libFuzzer harness for the GPD-3303S parsers: any bytes give a value or a
// Status, never a crash; accepted readings are finite and within the
// model's plausible range; a decoded STATUS? re-encodes to the same bits.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "drivers/gpd3303/protocol.h"
#include "test/fuzz/fuzz_check.h"

using namespace samara::drivers::gpd3303;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const ModelInfo& model = kGpd3303s;
  for (Reading r : {Reading::kSetVoltage, Reading::kSetCurrent, Reading::kOutputVoltage,
                    Reading::kOutputCurrent}) {
    samara::Result<double> v = ParseReadingReply(model, r, line);
    if (v.ok()) {
      const bool volts = r == Reading::kSetVoltage || r == Reading::kOutputVoltage;
      const double max = volts ? model.max_voltage_V : model.max_current_A;
      FUZZ_CHECK(std::isfinite(*v) && *v >= -0.05 * max && *v <= 1.05 * max);
    }
  }
  for (StatusBitOrder order : {StatusBitOrder::kManual, StatusBitOrder::kReversed}) {
    samara::Result<SupplyStatus> s = ParseStatusReply(line, order);
    if (s.ok() && s->legacy_form) {
      // The old form carries no baud; it round-trips through its own format.
      samara::Result<SupplyStatus> again = ParseStatusReply(FormatLegacyStatus(*s), order);
      FUZZ_CHECK(again.ok() && again->legacy_form && !again->baud &&
                 again->output_on == s->output_on);
    } else if (s.ok()) {
      samara::Result<SupplyStatus> again = ParseStatusReply(FormatStatus(*s, order), order);
      FUZZ_CHECK(again.ok());
      FUZZ_CHECK(again->output_on == s->output_on && again->baud == s->baud &&
                 again->tracking == s->tracking && again->beep == s->beep &&
                 again->ch1_constant_voltage == s->ch1_constant_voltage &&
                 again->ch2_constant_voltage == s->ch2_constant_voltage);
    }
  }
  samara::Result<Identity> id = ParseIdentityReply(line);
  if (id.ok()) FUZZ_CHECK(!id->manufacturer.empty() && !id->model.empty());
  (void)ParseErrorReply(line);
  (void)FindModel(line);

  // Device side: the emulator's parser, and what it accepts re-formats into
  // a command that fits the 15-character limit.
  samara::Result<Command> c = ParseCommandLine(model, line);
  if (c.ok() && c->kind == Command::Kind::kSetVoltage) {
    samara::Result<std::string> again = FormatSetVoltage(model, c->channel, c->value);
    FUZZ_CHECK(again.ok() && again->size() <= model.max_command_chars + 1);
  }
  if (c.ok() && c->kind == Command::Kind::kSetCurrent) {
    samara::Result<std::string> again = FormatSetCurrent(model, c->channel, c->value);
    FUZZ_CHECK(again.ok() && again->size() <= model.max_command_chars + 1);
  }
  return 0;
}
