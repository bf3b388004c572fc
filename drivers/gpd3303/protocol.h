// GW Instek GPD-3303S remote protocol: pure framing and parsing, no I/O.
//
// Commands are upper-case words ending in LF, at most 15 characters before
// the LF (GPD-3303S programming manual, "Command syntax"). Set commands are
// not answered; queries are answered with one line ending in CR or CR LF
// depending on the firmware. Readings may carry a unit suffix ("5.000V").
// The instrument ignores a command that arrives before it has finished the
// previous one, so the driver paces them (ModelInfo response times).
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include "lib/common/status.h"

namespace samara::drivers::gpd3303 {

/// Device facts, one row per supported model (libsigrok `models[]`). Every
/// setpoint is checked against its row before it goes on the wire.
struct ModelInfo {
  const char* model;  // as in the second field of *IDN?
  int channels;       // programmable channels (the fixed 5 V output is not)
  double max_voltage_V;
  double max_current_A;
  double voltage_step_V;
  double current_step_A;
  std::size_t max_command_chars;  // without the LF
  // Minimum times between a command and the next one.
  std::chrono::milliseconds set_response;
  std::chrono::milliseconds query_response;
  std::chrono::milliseconds status_response;
};
inline constexpr ModelInfo kGpd3303s = {
    "GPD-3303S", 2, 32.0, 3.2, 0.001, 0.001, 15,
    std::chrono::milliseconds(70), std::chrono::milliseconds(80), std::chrono::milliseconds(400)};
/// The row whose model matches (case-insensitively), or nullptr.
const ModelInfo* FindModel(std::string_view model);

/// Values the instrument accepts for BAUD<n>: 0 = 115200, 1 = 57600, 2 = 9600.
inline constexpr int kBaudRates[] = {115200, 57600, 9600};
bool IsSupportedBaud(int baud);

enum class Reading {
  kSetVoltage,     // VSET<n>?
  kSetCurrent,     // ISET<n>?
  kOutputVoltage,  // VOUT<n>?
  kOutputCurrent,  // IOUT<n>?
};

enum class TrackingMode { kIndependent = 0, kSeries = 1, kParallel = 2 };
const char* TrackingModeName(TrackingMode mode);  // "independent", "series", "parallel"

/// What a channel delivers in a tracking mode. In the tracking modes CH1 is
/// the master and CH2 follows it (a setpoint on CH2 is "Command not
/// allowed"): in series the voltage doubles on CH1, in parallel the current.
struct ChannelLimits {
  double max_voltage_V = 0.0;
  double max_current_A = 0.0;
  bool programmable = true;
};
ChannelLimits LimitsInMode(const ModelInfo& model, TrackingMode mode, int channel);
/// The model's row with CH1's ranges in `mode`, for formatting and parsing
/// the setpoints the instrument takes in that mode.
ModelInfo ModelInMode(const ModelInfo& model, TrackingMode mode);

// ---------------------------------------------------------------------------
// Commands (host → instrument). Each returns the full line including LF.

/// Rounds to the model's step (1 mV / 1 mA), then checks 0..max:
/// kInvalidArgument for NaN/inf or a bad channel, kOutOfRange outside.
Result<std::string> FormatSetVoltage(const ModelInfo& model, int channel, double voltage_V);
Result<std::string> FormatSetCurrent(const ModelInfo& model, int channel, double current_A);
Result<std::string> FormatQuery(const ModelInfo& model, Reading reading, int channel);
std::string FormatOutput(bool on);                 // OUT0 / OUT1
std::string FormatTracking(TrackingMode mode);     // TRACK0..2
Result<std::string> FormatBaud(int baud);          // BAUD0..2
inline constexpr std::string_view kStatusQuery = "STATUS?\n";
inline constexpr std::string_view kIdentifyQuery = "*IDN?\n";
inline constexpr std::string_view kErrorQuery = "ERR?\n";
/// Appends the LF after checking the 15-character limit (kOutOfRange).
Result<std::string> FrameCommand(const ModelInfo& model, std::string_view body);

/// Nearest multiple of `step`; the value the instrument will actually use.
double RoundToStep(double value, double step);

// ---------------------------------------------------------------------------
// Replies (instrument → host)

/// Strips a trailing CR, LF or CR LF. kInvalidArgument for an empty line or
/// one holding control bytes or non-ASCII garbage.
Result<std::string_view> UnframeReply(std::string_view line);

/// A reading: a finite number with an optional suffix that must be the
/// reading's unit (V or A). Never 0.0 for text that is not a number.
/// kOutOfRange for NaN/inf or a value far outside the model's range.
Result<double> ParseReadingReply(const ModelInfo& model, Reading reading, std::string_view line);

/// STATUS? bit order. The programming manual numbers bit 0 as the first
/// character (CH1 CC/CV) and bit 5, the sixth, as the output state; libsigrok
/// (gwinstek-gpd: sscanf "%1u%1u%1u%1u%1u%1u%1u%1u" into cc_cv_ch1, cc_cv_ch2,
/// track1, track2, beep, output_enabled, baud1, baud2) and PyGPD3303S read
/// it that way, so kManual is the default. kReversed (bit 7 first) is kept
/// as a setting only: an earlier note in the project's device facts said
/// the firmware of some units sends it reversed, with no public source; a
/// unit whose reported baud contradicts its port (the driver checks) is the
/// evidence to look for before choosing it.
enum class StatusBitOrder { kManual, kReversed };
/// "manual" | "reversed" ("firmware", the reversed order's earlier name, is
/// still accepted).
Result<StatusBitOrder> ParseStatusBitOrder(std::string_view name);
const char* StatusBitOrderName(StatusBitOrder order);

/// STATUS? contents. Bits (manual numbering): 0 CH1 CV(1)/CC(0), 1 CH2 CV/CC,
/// 2-3 tracking (01 independent, 11 series, 10 parallel, read as bit2 bit3),
/// 4 beep, 5 output, 6-7 baud (00 115200, 01 57600, 10 9600).
struct SupplyStatus {
  bool ch1_constant_voltage = true;
  bool ch2_constant_voltage = true;
  TrackingMode tracking = TrackingMode::kIndependent;
  bool beep = false;
  bool output_on = false;
  /// Absent in the old form, which does not report it.
  std::optional<int> baud = 115200;
  /// The reply was the old form (firmware below about 2.00), which two more
  /// lines follow.
  bool legacy_form = false;
};
/// Lines that follow an old-form STATUS? reply (libsigrok reads and ignores
/// them).
inline constexpr int kLegacyStatusExtraLines = 2;
/// Eight '0'/'1' characters (whitespace between them allowed, as sscanf's
/// %1u skips it) decoded in `order`; or the old form of firmware below
/// about 2.00, "%1u %1u %1u %1u %1u X %1u X" (CH1, CH2, track, track, beep,
/// X, output, X, in the manual's order whatever `order` says), as libsigrok
/// parses it. kInvalidArgument for other text and for the unused codes
/// (tracking 00, baud 11).
Result<SupplyStatus> ParseStatusReply(std::string_view line, StatusBitOrder order);
/// Device side: the eight characters (no terminator).
std::string FormatStatus(const SupplyStatus& status, StatusBitOrder order);
/// Device side: the old form's first line, "1 1 0 1 0 X 1 X".
std::string FormatLegacyStatus(const SupplyStatus& status);

/// *IDN? reply `GW INSTEK,GPD-3303S,SN:EM812345,V1.00`.
struct Identity {
  std::string manufacturer;
  std::string model;
  std::string serial;    // without "SN:"
  std::string firmware;  // without the leading "V"
};
Result<Identity> ParseIdentityReply(std::string_view line);

/// ERR? reply: the text, kFailedPrecondition with that text unless it says
/// there is no error ("No Error.").
Status ParseErrorReply(std::string_view line);

// ---------------------------------------------------------------------------
// Instrument side, for the emulator and round-trip tests.

struct Command {
  enum class Kind {
    kSetVoltage, kSetCurrent, kQuery, kOutput, kTracking, kBeep, kBaud,
    kStatus, kIdentify, kError,
  };
  Kind kind = Kind::kStatus;
  int channel = 0;           // kSetVoltage, kSetCurrent, kQuery
  Reading reading = Reading::kSetVoltage;  // kQuery
  double value = 0.0;        // kSetVoltage, kSetCurrent
  int mode = 0;              // kOutput, kTracking, kBeep, kBaud
};
/// Parses one command line as the instrument would (case-insensitive, LF
/// optional). kInvalidArgument for anything it would reject.
Result<Command> ParseCommandLine(const ModelInfo& model, std::string_view line);

enum class ReplyTerminator { kCr, kCrLf };
std::string FrameReply(std::string_view text, ReplyTerminator terminator);
/// "5.000V" / "1.250A" as the instrument prints a reading.
std::string FormatReading(Reading reading, double value);

}  // namespace samara::drivers::gpd3303
