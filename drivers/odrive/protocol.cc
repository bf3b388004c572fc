#include "drivers/odrive/protocol.h"

#include <charconv>
#include <cassert>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "lib/common/text.h"

namespace samara::drivers::odrive {
namespace {

constexpr std::string_view kSpaces = " \t";

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string_view StripTerminator(std::string_view s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool IsPrintable(std::string_view s) {
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c >= 0x7f) return false;
  }
  return true;
}

bool IsPropertyName(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::vector<std::string_view> SplitWords(std::string_view s) {
  std::vector<std::string_view> words;
  while (true) {
    const std::size_t begin = s.find_first_not_of(kSpaces);
    if (begin == std::string_view::npos) break;
    s.remove_prefix(begin);
    const std::size_t end = s.find_first_of(kSpaces);
    words.push_back(s.substr(0, end));
    if (end == std::string_view::npos) break;
    s.remove_prefix(end);
  }
  return words;
}

// One finite decimal number and nothing else. Never yields 0.0 for text
// that is not a number: that is the classic bug of atof-based clients.
Result<double> ParseNumber(std::string_view token, std::string_view what) {
  if (token.empty()) return InvalidArgumentError(fmt::format("odrive: empty {}", what));
  double value = 0.0;
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    return OutOfRangeError(fmt::format("odrive: {} {} overflows a double", what, QuoteForMessage(token)));
  }
  if (ec != std::errc() || ptr != end) {
    return InvalidArgumentError(fmt::format("odrive: {} {} is not a number", what, QuoteForMessage(token)));
  }
  if (!std::isfinite(value)) {
    return OutOfRangeError(fmt::format("odrive: {} {} is not finite", what, QuoteForMessage(token)));
  }
  return value;
}

Result<int64_t> ParseInteger(std::string_view token, std::string_view what) {
  if (token.empty()) return InvalidArgumentError(fmt::format("odrive: empty {}", what));
  int64_t value = 0;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    return OutOfRangeError(fmt::format("odrive: {} {} overflows int64", what, QuoteForMessage(token)));
  }
  if (ec != std::errc() || ptr != end) {
    return InvalidArgumentError(fmt::format("odrive: {} {} is not an integer", what, QuoteForMessage(token)));
  }
  return value;
}

// The reply text after unframing, with firmware complaints turned into
// errors so no caller can mistake "invalid property" for a value.
Result<std::string_view> ReplyText(std::string_view line, bool expect_checksum) {
  Result<std::string_view> text = UnframeReply(line, expect_checksum);
  if (!text.ok()) return text.status();
  if (IsErrorReply(*text)) {
    return FailedPreconditionError(fmt::format("odrive: device replied {}", QuoteForMessage(*text)));
  }
  return text;
}

Status CheckAxis(int axis) {
  if (axis < 0 || axis >= kOdriveV3.axis_count) {
    return OutOfRangeError(fmt::format("odrive: axis {} outside 0..{}", axis,
                                       kOdriveV3.axis_count - 1));
  }
  return Status::Ok();
}

}  // namespace

const char* AxisStateName(int state) {
  switch (static_cast<AxisState>(state)) {
    case AxisState::kUndefined: return "undefined";
    case AxisState::kIdle: return "idle";
    case AxisState::kStartupSequence: return "startup_sequence";
    case AxisState::kFullCalibrationSequence: return "full_calibration_sequence";
    case AxisState::kMotorCalibration: return "motor_calibration";
    case AxisState::kSensorlessControl: return "sensorless_control";
    case AxisState::kEncoderIndexSearch: return "encoder_index_search";
    case AxisState::kEncoderOffsetCalibration: return "encoder_offset_calibration";
    case AxisState::kClosedLoopControl: return "closed_loop_control";
    case AxisState::kLockinSpin: return "lockin_spin";
    case AxisState::kEncoderDirFind: return "encoder_dir_find";
    case AxisState::kHoming: return "homing";
  }
  return "unknown";
}

std::string FirmwareVersion::ToString() const {
  return fmt::format("{}.{}.{}", major, minor, revision);
}

Result<FirmwareVersion> MakeFirmwareVersion(int64_t major, int64_t minor, int64_t revision) {
  for (int64_t part : {major, minor, revision}) {
    if (part < 0 || part > 255) {
      return OutOfRangeError(fmt::format("odrive: firmware version {}.{}.{} has a part outside 0..255",
                                         major, minor, revision));
    }
  }
  return FirmwareVersion{static_cast<int>(major), static_cast<int>(minor),
                         static_cast<int>(revision)};
}

std::string AxisProperty(int axis, std::string_view suffix) {
  return fmt::format("axis{}.{}", axis, suffix);
}

uint8_t Checksum(std::string_view bytes) {
  uint8_t sum = 0;
  for (char c : bytes) sum ^= static_cast<uint8_t>(c);
  return sum;
}

Result<std::string> FrameCommand(std::string_view body, const LineOptions& options) {
  // '!' ends a line in the firmware's reader, as CR and LF do: inside a
  // body or a comment it would cut the line in two.
  if (body.empty() || !IsPrintable(body) || body.find_first_of("*;!") != std::string_view::npos) {
    return InvalidArgumentError(
        fmt::format("odrive: command body {} is empty or has control "
                    "characters, '*', ';' or '!'",
                    QuoteForMessage(body)));
  }
  if (!IsPrintable(options.comment) ||
      options.comment.find_first_of("*;!") != std::string_view::npos) {
    return InvalidArgumentError(
        fmt::format("odrive: comment {} has control characters, '*', ';' or '!'",
                    QuoteForMessage(options.comment)));
  }
  std::string line(body);
  if (options.checksum) {
    line += ' ';
    // Computed over everything before '*', the separating space included,
    // as the firmware does.
    line += fmt::format("*{}", Checksum(line));
  }
  if (!options.comment.empty()) {
    line += " ; ";
    line += options.comment;
  }
  line += '\n';
  if (line.size() > kOdriveV3.max_line_length) {
    return OutOfRangeError(fmt::format("odrive: line of {} bytes exceeds the firmware's {}",
                                       line.size(), kOdriveV3.max_line_length));
  }
  return line;
}

std::string FormatNumber(double value) {
  std::string s = fmt::format("{:.6f}", value);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

Result<std::string> FormatVelocity(int axis, double velocity, std::optional<double> torque_ff,
                                   const LineOptions& options, double units_per_turn) {
  SAMARA_RETURN_IF_ERROR(CheckAxis(axis));
  assert(std::isfinite(units_per_turn) && units_per_turn > 0.0);
  if (!std::isfinite(velocity)) {
    return InvalidArgumentError(fmt::format("odrive: velocity setpoint {} is not finite", velocity));
  }
  if (std::abs(velocity) > kOdriveV3.max_velocity_turns_per_s) {
    return OutOfRangeError(fmt::format("odrive: velocity {} turns/s exceeds the device maximum {}",
                                       velocity, kOdriveV3.max_velocity_turns_per_s));
  }
  std::string body = fmt::format("v {} {}", axis, FormatNumber(velocity * units_per_turn));
  if (torque_ff.has_value()) {
    if (!std::isfinite(*torque_ff)) {
      return InvalidArgumentError(fmt::format("odrive: torque feed-forward {} is not finite",
                                              *torque_ff));
    }
    if (std::abs(*torque_ff) > kOdriveV3.max_torque_ff) {
      return OutOfRangeError(fmt::format("odrive: torque feed-forward {} exceeds the device maximum {}",
                                         *torque_ff, kOdriveV3.max_torque_ff));
    }
    body += ' ';
    body += FormatNumber(*torque_ff);
  }
  return FrameCommand(body, options);
}

Result<std::string> FormatFeedbackQuery(int axis, const LineOptions& options) {
  SAMARA_RETURN_IF_ERROR(CheckAxis(axis));
  return FrameCommand(fmt::format("f {}", axis), options);
}

Result<std::string> FormatWatchdogFeed(int axis, const LineOptions& options) {
  SAMARA_RETURN_IF_ERROR(CheckAxis(axis));
  return FrameCommand(fmt::format("u {}", axis), options);
}

Result<std::string> FormatRead(std::string_view property, const LineOptions& options) {
  if (!IsPropertyName(property)) {
    return InvalidArgumentError(fmt::format("odrive: {} is not a property name", QuoteForMessage(property)));
  }
  return FrameCommand(fmt::format("r {}", property), options);
}

Result<std::string> FormatWrite(std::string_view property, double value,
                                const LineOptions& options) {
  if (!IsPropertyName(property)) {
    return InvalidArgumentError(fmt::format("odrive: {} is not a property name", QuoteForMessage(property)));
  }
  if (!std::isfinite(value)) {
    return InvalidArgumentError(fmt::format("odrive: value {} for {} is not finite", value, property));
  }
  return FrameCommand(fmt::format("w {} {}", property, FormatNumber(value)), options);
}

Result<std::string> FormatWrite(std::string_view property, int64_t value,
                                const LineOptions& options) {
  if (!IsPropertyName(property)) {
    return InvalidArgumentError(fmt::format("odrive: {} is not a property name", QuoteForMessage(property)));
  }
  return FrameCommand(fmt::format("w {} {}", property, value), options);
}

Result<std::string_view> UnframeReply(std::string_view line, bool expect_checksum) {
  std::string_view text = StripTerminator(line);
  const std::size_t star = text.rfind('*');
  if (expect_checksum) {
    if (star == std::string_view::npos) {
      return DataLossError(fmt::format("odrive: reply {} has no checksum", QuoteForMessage(text)));
    }
    const std::string_view digits = Trim(text.substr(star + 1));
    unsigned value = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() || value > 255) {
      return DataLossError(fmt::format("odrive: reply {} has a malformed checksum", QuoteForMessage(text)));
    }
    const std::string_view payload = text.substr(0, star);
    const uint8_t expected = Checksum(payload);
    if (value != expected) {
      return DataLossError(fmt::format("odrive: reply {} checksum {} != computed {}", QuoteForMessage(text),
                                       value, expected));
    }
    text = payload;
  } else if (star != std::string_view::npos) {
    return InvalidArgumentError(
        fmt::format("odrive: reply {} carries a checksum the request did not ask for", QuoteForMessage(text)));
  }
  text = Trim(text);
  if (text.empty()) return InvalidArgumentError("odrive: empty reply");
  return text;
}

bool IsErrorReply(std::string_view text) {
  text = Trim(text);
  return text.starts_with("invalid") || text.starts_with("unknown") ||
         text.starts_with("Invalid") || text.starts_with("Unknown") ||
         text.starts_with("not implemented");
}

bool IsUnknownCommandReply(std::string_view text) { return Trim(text) == "unknown command"; }

Result<Feedback> ParseFeedbackReply(std::string_view line, bool expect_checksum) {
  Result<std::string_view> text = ReplyText(line, expect_checksum);
  if (!text.ok()) return text.status();
  const std::vector<std::string_view> words = SplitWords(*text);
  if (words.size() != 2) {
    return InvalidArgumentError(
        fmt::format("odrive: feedback reply {} has {} fields, expected 'pos vel'", QuoteForMessage(*text),
                    words.size()));
  }
  Result<double> pos = ParseNumber(words[0], "feedback position");
  if (!pos.ok()) return pos.status();
  Result<double> vel = ParseNumber(words[1], "feedback velocity");
  if (!vel.ok()) return vel.status();
  return Feedback{*pos, *vel};
}

Result<double> ParseFloatReply(std::string_view line, bool expect_checksum) {
  Result<std::string_view> text = ReplyText(line, expect_checksum);
  if (!text.ok()) return text.status();
  return ParseNumber(*text, "property value");
}

Result<int64_t> ParseIntegerReply(std::string_view line, bool expect_checksum) {
  Result<std::string_view> text = ReplyText(line, expect_checksum);
  if (!text.ok()) return text.status();
  return ParseInteger(*text, "property value");
}

Result<bool> ParseBoolReply(std::string_view line, bool expect_checksum) {
  Result<std::string_view> text = ReplyText(line, expect_checksum);
  if (!text.ok()) return text.status();
  if (*text == "1" || *text == "True" || *text == "true") return true;
  if (*text == "0" || *text == "False" || *text == "false") return false;
  return InvalidArgumentError(fmt::format("odrive: {} is not a bool", QuoteForMessage(*text)));
}

Result<Command> ParseCommandLine(std::string_view line) {
  line = StripTerminator(line);
  const std::size_t semicolon = line.find(';');
  if (semicolon != std::string_view::npos) line = line.substr(0, semicolon);
  if (!IsPrintable(line)) {
    return InvalidArgumentError(fmt::format("odrive: request {} holds control bytes", QuoteForMessage(line)));
  }
  Command command;
  const std::size_t star = line.find('*');
  if (star != std::string_view::npos) {
    const std::string_view digits = Trim(line.substr(star + 1));
    unsigned value = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() ||
        value != Checksum(line.substr(0, star))) {
      return DataLossError(fmt::format("odrive: request {} fails its checksum", QuoteForMessage(line)));
    }
    command.had_checksum = true;
    line = line.substr(0, star);
  }
  const std::vector<std::string_view> words = SplitWords(line);
  if (words.empty()) return InvalidArgumentError("odrive: empty request");
  if (words[0].size() != 1) {
    return InvalidArgumentError(fmt::format("odrive: unknown command {}", QuoteForMessage(words[0])));
  }
  command.op = words[0][0];
  for (std::size_t i = 1; i < words.size(); ++i) command.args.emplace_back(words[i]);
  return command;
}

std::string FrameReply(std::string_view text, bool with_checksum) {
  std::string line(text);
  if (with_checksum) line += fmt::format("*{}", Checksum(text));
  line += "\r\n";
  return line;
}

}  // namespace samara::drivers::odrive
