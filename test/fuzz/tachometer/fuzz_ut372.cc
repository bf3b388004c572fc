// libFuzzer harness for the UT372 path: the input is read both as CH9325
// HID reports (de-framed) and as the plain byte stream, then framed into
// lines and parsed as packets.
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "drivers/tachometer/ut372_protocol.h"
#include "test/fuzz/fuzz_check.h"

using namespace samara::tachometer;
using samara::Result;

namespace {

void ParseStream(std::span<const uint8_t> stream, bool sync_first) {
  LineFramer framer(2 * kUt372PacketBytes, sync_first);
  std::vector<std::string> lines;
  // Two pushes so a line can straddle reads, as it does on the wire.
  const size_t half = stream.size() / 2;
  framer.Push(stream.first(half), &lines);
  framer.Push(stream.subspan(half), &lines);
  for (const std::string& line : lines) {
    FUZZ_CHECK(line.size() <= 2 * kUt372PacketBytes + 1);
    const auto bytes = std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(line.data()),
                                                line.size());
    Ut372Error reason = Ut372Error::kNone;
    Result<Ut372Reading> reading = ParseUt372Packet(bytes, &reason);
    if (!reading.ok()) {
      FUZZ_CHECK(reason != Ut372Error::kNone);
      continue;
    }
    FUZZ_CHECK(reading->value >= 0.0 && reading->value <= 99999.0);
    FUZZ_CHECK(reading->decimals >= 0 && reading->decimals <= 4);
    // The encoder reproduces what the parser read.
    const auto packet = EncodeUt372Packet(reading->value, reading->decimals);
    Result<Ut372Reading> again = ParseUt372Packet(packet);
    FUZZ_CHECK(again.ok());
    FUZZ_CHECK(std::abs(again->value - reading->value) <= 1e-9 * (1.0 + reading->value));
    Result<double> rpm = Ut372SpeedRpm(*reading, Ut372Policy{});
    if (rpm.ok()) FUZZ_CHECK(std::isfinite(RpmToRadPerS(*rpm)) && *rpm < 99999.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> input(data, size);
  std::vector<uint8_t> stream;
  size_t bad = 0;
  for (size_t at = 0; at < size; at += kCh9325ReportBytes) {
    const auto report = input.subspan(at, std::min(kCh9325ReportBytes, size - at));
    Result<std::span<const uint8_t>> payload = Ch9325Payload(report);
    if (payload.ok()) {
      FUZZ_CHECK(payload->size() <= kCh9325MaxPayload);
      stream.insert(stream.end(), payload->begin(), payload->end());
    } else {
      ++bad;
    }
  }
  (void)bad;
  ParseStream(stream, true);
  ParseStream(input, false);
  return 0;
}
