#include "drivers/gpd3303/protocol.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "lib/common/text.h"

namespace samara::drivers::gpd3303 {
namespace {

char Upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return Upper(x) == Upper(y); });
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}


const char* ReadingHead(Reading reading) {
  switch (reading) {
    case Reading::kSetVoltage: return "VSET";
    case Reading::kSetCurrent: return "ISET";
    case Reading::kOutputVoltage: return "VOUT";
    case Reading::kOutputCurrent: return "IOUT";
  }
  return "?";
}

char ReadingUnit(Reading reading) {
  return (reading == Reading::kSetVoltage || reading == Reading::kOutputVoltage) ? 'V' : 'A';
}

double ReadingMax(const ModelInfo& model, Reading reading) {
  return ReadingUnit(reading) == 'V' ? model.max_voltage_V : model.max_current_A;
}

Status CheckChannel(const ModelInfo& model, int channel) {
  if (channel < 1 || channel > model.channels) {
    return InvalidArgumentError(fmt::format("gpd3303: channel {} outside 1..{} of the {}", channel,
                                            model.channels, model.model));
  }
  return Status::Ok();
}

Result<double> ParseNumber(std::string_view token, std::string_view what) {
  double value = 0.0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value, std::chars_format::general);
  if (token.empty() || ec == std::errc::invalid_argument || ptr != end) {
    return InvalidArgumentError(fmt::format("gpd3303: {} {} is not a number", what, QuoteForMessage(token)));
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    return OutOfRangeError(fmt::format("gpd3303: {} {} is not finite", what, QuoteForMessage(token)));
  }
  return value;
}

Result<std::string> FormatSetpoint(const ModelInfo& model, const char* head, int channel,
                                   double value, double step, double max, const char* unit) {
  SAMARA_RETURN_IF_ERROR(CheckChannel(model, channel));
  if (!std::isfinite(value)) {
    return InvalidArgumentError(fmt::format("gpd3303: {}{} setpoint {} is not finite", head,
                                            channel, value));
  }
  // + 0.0 turns -0.0 into 0.0, which the instrument would not parse.
  const double rounded = RoundToStep(value, step) + 0.0;
  if (rounded < 0.0 || rounded > max) {
    return OutOfRangeError(fmt::format("gpd3303: {}{} setpoint {} {} outside 0..{} {} of the {}",
                                       head, channel, value, unit, max, unit, model.model));
  }
  // Three decimals are exactly the 1 mV / 1 mA step.
  return FrameCommand(model, fmt::format("{}{}:{:.3f}", head, channel, rounded));
}

}  // namespace

const ModelInfo* FindModel(std::string_view model) {
  static constexpr std::array<const ModelInfo*, 1> kModels = {&kGpd3303s};
  for (const ModelInfo* m : kModels) {
    if (EqualsIgnoreCase(Trim(model), m->model)) return m;
  }
  return nullptr;
}

bool IsSupportedBaud(int baud) {
  return std::find(std::begin(kBaudRates), std::end(kBaudRates), baud) != std::end(kBaudRates);
}

double RoundToStep(double value, double step) { return std::round(value / step) * step; }

Result<std::string> FrameCommand(const ModelInfo& model, std::string_view body) {
  if (body.empty() || body.size() > model.max_command_chars) {
    return OutOfRangeError(fmt::format("gpd3303: command {} has {} characters, the {} takes 1..{}",
                                       QuoteForMessage(body), body.size(), model.model,
                                       model.max_command_chars));
  }
  for (char c : body) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
      return InvalidArgumentError(fmt::format("gpd3303: command {} has control bytes", QuoteForMessage(body)));
    }
  }
  std::string line(body);
  line += '\n';
  return line;
}

Result<std::string> FormatSetVoltage(const ModelInfo& model, int channel, double voltage_V) {
  return FormatSetpoint(model, "VSET", channel, voltage_V, model.voltage_step_V,
                        model.max_voltage_V, "V");
}

Result<std::string> FormatSetCurrent(const ModelInfo& model, int channel, double current_A) {
  return FormatSetpoint(model, "ISET", channel, current_A, model.current_step_A,
                        model.max_current_A, "A");
}

Result<std::string> FormatQuery(const ModelInfo& model, Reading reading, int channel) {
  SAMARA_RETURN_IF_ERROR(CheckChannel(model, channel));
  return FrameCommand(model, fmt::format("{}{}?", ReadingHead(reading), channel));
}

std::string FormatOutput(bool on) { return on ? "OUT1\n" : "OUT0\n"; }

const char* TrackingModeName(TrackingMode mode) {
  switch (mode) {
    case TrackingMode::kIndependent:
      return "independent";
    case TrackingMode::kSeries:
      return "series";
    case TrackingMode::kParallel:
      return "parallel";
  }
  return "unknown";
}

ChannelLimits LimitsInMode(const ModelInfo& model, TrackingMode mode, int channel) {
  ChannelLimits l{model.max_voltage_V, model.max_current_A, true};
  if (mode == TrackingMode::kIndependent) return l;
  if (channel != 1) return {0.0, 0.0, false};
  if (mode == TrackingMode::kSeries) l.max_voltage_V *= 2.0;
  if (mode == TrackingMode::kParallel) l.max_current_A *= 2.0;
  return l;
}

ModelInfo ModelInMode(const ModelInfo& model, TrackingMode mode) {
  ModelInfo m = model;
  const ChannelLimits l = LimitsInMode(model, mode, 1);
  m.max_voltage_V = l.max_voltage_V;
  m.max_current_A = l.max_current_A;
  return m;
}

std::string FormatTracking(TrackingMode mode) {
  return fmt::format("TRACK{}\n", static_cast<int>(mode));
}

Result<std::string> FormatBaud(int baud) {
  for (int i = 0; i < static_cast<int>(std::size(kBaudRates)); ++i) {
    if (kBaudRates[i] == baud) return fmt::format("BAUD{}\n", i);
  }
  return InvalidArgumentError(
      fmt::format("gpd3303: baud {} not one of 115200, 57600, 9600", baud));
}

Result<std::string_view> UnframeReply(std::string_view line) {
  if (line.ends_with("\r\n")) {
    line.remove_suffix(2);
  } else if (line.ends_with('\r') || line.ends_with('\n')) {
    line.remove_suffix(1);
  }
  for (char ch : line) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c >= 0x7f) {
      return InvalidArgumentError(fmt::format("gpd3303: reply {} holds control or non-ASCII bytes",
                                              QuoteForMessage(line)));
    }
  }
  line = Trim(line);
  if (line.empty()) return InvalidArgumentError("gpd3303: empty reply");
  return line;
}

Result<double> ParseReadingReply(const ModelInfo& model, Reading reading, std::string_view line) {
  Result<std::string_view> text = UnframeReply(line);
  if (!text.ok()) return text.status();
  std::string_view number = *text;
  const char unit = ReadingUnit(reading);
  if (!number.empty() && Upper(number.back()) == unit) number.remove_suffix(1);
  Result<double> value = ParseNumber(Trim(number), fmt::format("{} reading", ReadingHead(reading)));
  if (!value.ok()) return value.status();
  // A reading may sit a little outside the settable range (offset, noise);
  // far outside it is a corrupted reply, not a measurement.
  const double max = ReadingMax(model, reading);
  if (*value < -0.05 * max || *value > 1.05 * max) {
    return OutOfRangeError(fmt::format("gpd3303: {} reading {} outside the {}'s range 0..{} {}",
                                       ReadingHead(reading), *value, model.model, max, unit));
  }
  return value;
}

Result<StatusBitOrder> ParseStatusBitOrder(std::string_view name) {
  if (name == "manual") return StatusBitOrder::kManual;
  if (name == "reversed" || name == "firmware") return StatusBitOrder::kReversed;
  return InvalidArgumentError(fmt::format(
      "gpd3303: status_bit_order {} is not 'manual' or 'reversed'", QuoteForMessage(name)));
}

const char* StatusBitOrderName(StatusBitOrder order) {
  return order == StatusBitOrder::kManual ? "manual" : "reversed";
}

namespace {

// sscanf's "%1u" after optional whitespace: one digit, or -1.
int ScanDigit(std::string_view* text) {
  size_t i = 0;
  while (i < text->size() && ((*text)[i] == ' ' || (*text)[i] == '\t')) ++i;
  if (i >= text->size() || (*text)[i] < '0' || (*text)[i] > '9') return -1;
  const int d = (*text)[i] - '0';
  text->remove_prefix(i + 1);
  return d;
}

Result<SupplyStatus> DecodeStatusBits(const std::array<int, 8>& bits, std::string_view text,
                                      const char* form) {
  auto bit = [&](int i) { return bits[i] == 1; };
  SupplyStatus status;
  status.ch1_constant_voltage = bit(0);
  status.ch2_constant_voltage = bit(1);
  if (!bit(2) && bit(3)) {
    status.tracking = TrackingMode::kIndependent;
  } else if (bit(2) && bit(3)) {
    status.tracking = TrackingMode::kSeries;
  } else if (bit(2) && !bit(3)) {
    status.tracking = TrackingMode::kParallel;
  } else {
    return InvalidArgumentError(fmt::format("gpd3303: STATUS? reply {} has tracking code 00 ({})",
                                            QuoteForMessage(text), form));
  }
  status.beep = bit(4);
  status.output_on = bit(5);
  if (bits[6] < 0) {
    status.baud.reset();
  } else if (!bit(6) && !bit(7)) {
    status.baud = 115200;
  } else if (!bit(6) && bit(7)) {
    status.baud = 57600;
  } else if (bit(6) && !bit(7)) {
    status.baud = 9600;
  } else {
    return InvalidArgumentError(fmt::format("gpd3303: STATUS? reply {} has baud code 11 ({})",
                                            QuoteForMessage(text), form));
  }
  return status;
}

}  // namespace

Result<SupplyStatus> ParseStatusReply(std::string_view line, StatusBitOrder order) {
  Result<std::string_view> text = UnframeReply(line);
  if (!text.ok()) return text.status();
  std::array<int, 8> digits{};
  std::string_view rest = *text;
  int n = 0;
  while (n < 8) {
    const int d = ScanDigit(&rest);
    if (d < 0) break;
    digits[n++] = d;
  }
  auto binary = [&](int count) {
    for (int i = 0; i < count; ++i) {
      if (digits[i] > 1) return false;
    }
    return true;
  };
  if (n == 8 && Trim(rest).empty()) {
    if (!binary(8)) {
      return InvalidArgumentError(fmt::format(
          "gpd3303: STATUS? reply {} has a digit that is not 0 or 1", QuoteForMessage(*text)));
    }
    std::array<int, 8> bits{};
    for (int i = 0; i < 8; ++i) bits[i] = digits[order == StatusBitOrder::kManual ? i : 7 - i];
    return DecodeStatusBits(bits, *text,
                            order == StatusBitOrder::kManual ? "decoded in the manual's bit order"
                                                             : "decoded in reversed bit order");
  }
  // The old form: five digits, 'X', the output digit, then an 'X' that
  // sscanf's count does not depend on.
  if (n == 5 && binary(5)) {
    std::string_view after = rest;
    while (!after.empty() && (after.front() == ' ' || after.front() == '\t'))
      after.remove_prefix(1);
    if (!after.empty() && after.front() == 'X') {
      after.remove_prefix(1);
      const int output = ScanDigit(&after);
      if (output == 0 || output == 1) {
        const std::array<int, 8> bits = {digits[0], digits[1], digits[2], digits[3],
                                         digits[4], output,    -1,        -1};
        Result<SupplyStatus> s = DecodeStatusBits(bits, *text, "old form");
        if (s.ok()) s->legacy_form = true;
        return s;
      }
    }
  }
  return InvalidArgumentError(
      fmt::format("gpd3303: STATUS? reply {} is neither eight 0/1 digits nor the old form "
                  "\"%1u %1u %1u %1u %1u X %1u X\"",
                  QuoteForMessage(*text)));
}

std::string FormatStatus(const SupplyStatus& status, StatusBitOrder order) {
  std::array<bool, 8> bits{};
  bits[0] = status.ch1_constant_voltage;
  bits[1] = status.ch2_constant_voltage;
  bits[2] = status.tracking != TrackingMode::kIndependent;
  bits[3] = status.tracking != TrackingMode::kParallel;
  bits[4] = status.beep;
  bits[5] = status.output_on;
  bits[6] = status.baud == 9600;
  bits[7] = status.baud == 57600;
  std::string out(8, '0');
  for (int i = 0; i < 8; ++i) {
    out[order == StatusBitOrder::kManual ? i : 7 - i] = bits[i] ? '1' : '0';
  }
  return out;
}

std::string FormatLegacyStatus(const SupplyStatus& status) {
  return fmt::format("{} {} {} {} {} X {} X", status.ch1_constant_voltage ? 1 : 0,
                     status.ch2_constant_voltage ? 1 : 0,
                     status.tracking != TrackingMode::kIndependent ? 1 : 0,
                     status.tracking != TrackingMode::kParallel ? 1 : 0, status.beep ? 1 : 0,
                     status.output_on ? 1 : 0);
}

Result<Identity> ParseIdentityReply(std::string_view line) {
  Result<std::string_view> text = UnframeReply(line);
  if (!text.ok()) return text.status();
  std::vector<std::string_view> fields;
  std::string_view rest = *text;
  while (true) {
    const std::size_t comma = rest.find(',');
    fields.push_back(Trim(rest.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (fields.size() != 4 || fields[0].empty() || fields[1].empty()) {
    return InvalidArgumentError(fmt::format(
        "gpd3303: *IDN? reply {} is not 'maker,model,SN:serial,Vversion'", QuoteForMessage(*text)));
  }
  Identity id;
  id.manufacturer = std::string(fields[0]);
  id.model = std::string(fields[1]);
  std::string_view serial = fields[2];
  if (serial.size() >= 3 && EqualsIgnoreCase(serial.substr(0, 3), "SN:")) serial.remove_prefix(3);
  id.serial = std::string(serial);
  std::string_view firmware = fields[3];
  if (!firmware.empty() && Upper(firmware.front()) == 'V') firmware.remove_prefix(1);
  id.firmware = std::string(firmware);
  return id;
}

Status ParseErrorReply(std::string_view line) {
  Result<std::string_view> text = UnframeReply(line);
  if (!text.ok()) return text.status();
  std::string_view t = *text;
  if (t.size() >= 8 && EqualsIgnoreCase(t.substr(0, 8), "No Error")) return Status::Ok();
  return FailedPreconditionError(fmt::format("gpd3303: instrument reports {}", QuoteForMessage(t)));
}

Result<Command> ParseCommandLine(const ModelInfo& model, std::string_view line) {
  if (line.ends_with('\n')) line.remove_suffix(1);
  if (line.empty() || line.size() > model.max_command_chars) {
    return InvalidArgumentError(fmt::format("gpd3303: command {} is empty or over {} characters",
                                            QuoteForMessage(line), model.max_command_chars));
  }
  std::string upper(line);
  std::transform(upper.begin(), upper.end(), upper.begin(), Upper);
  std::string_view s = upper;
  Command command;
  auto bad = [&]() {
    return InvalidArgumentError(fmt::format("gpd3303: command {} not understood", QuoteForMessage(line)));
  };
  auto single_digit = [&](std::string_view head, int max_mode) -> Result<int> {
    const std::string_view arg = s.substr(head.size());
    if (arg.size() != 1 || arg[0] < '0' || arg[0] > '0' + max_mode) return bad();
    return arg[0] - '0';
  };
  if (s == "STATUS?") {
    command.kind = Command::Kind::kStatus;
    return command;
  }
  if (s == "*IDN?") {
    command.kind = Command::Kind::kIdentify;
    return command;
  }
  if (s == "ERR?") {
    command.kind = Command::Kind::kError;
    return command;
  }
  struct Mode {
    std::string_view head;
    Command::Kind kind;
    int max_mode;
  };
  // TRACK before the four-letter heads so "TRACK" never reads as something else.
  for (const Mode& m : {Mode{"TRACK", Command::Kind::kTracking, 2},
                        Mode{"BEEP", Command::Kind::kBeep, 1},
                        Mode{"BAUD", Command::Kind::kBaud, 2},
                        Mode{"OUT", Command::Kind::kOutput, 1}}) {
    if (s.starts_with(m.head)) {
      Result<int> mode = single_digit(m.head, m.max_mode);
      if (!mode.ok()) return mode.status();
      command.kind = m.kind;
      command.mode = *mode;
      return command;
    }
  }
  for (Reading reading : {Reading::kSetVoltage, Reading::kSetCurrent, Reading::kOutputVoltage,
                          Reading::kOutputCurrent}) {
    const std::string_view head = ReadingHead(reading);
    if (!s.starts_with(head) || s.size() < head.size() + 2) continue;
    const char digit = s[head.size()];
    if (digit < '1' || digit > '0' + model.channels) return bad();
    command.channel = digit - '0';
    const std::string_view tail = s.substr(head.size() + 1);
    if (tail == "?") {
      command.kind = Command::Kind::kQuery;
      command.reading = reading;
      return command;
    }
    const bool settable = reading == Reading::kSetVoltage || reading == Reading::kSetCurrent;
    if (!settable || tail.front() != ':') return bad();
    Result<double> value = ParseNumber(tail.substr(1), "setpoint");
    if (!value.ok()) return value.status();
    const double max = ReadingMax(model, reading);
    if (*value < 0.0 || *value > max) {
      return OutOfRangeError(fmt::format("gpd3303: command {} outside 0..{}", QuoteForMessage(line), max));
    }
    command.kind = reading == Reading::kSetVoltage ? Command::Kind::kSetVoltage
                                                   : Command::Kind::kSetCurrent;
    command.value = *value;
    return command;
  }
  return bad();
}

std::string FrameReply(std::string_view text, ReplyTerminator terminator) {
  std::string line(text);
  line += terminator == ReplyTerminator::kCr ? "\r" : "\r\n";
  return line;
}

std::string FormatReading(Reading reading, double value) {
  return fmt::format("{:.3f}{}", value, ReadingUnit(reading));
}

}  // namespace samara::drivers::gpd3303
