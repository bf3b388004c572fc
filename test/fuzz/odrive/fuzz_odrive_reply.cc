// libFuzzer harness for the ODrive ASCII parsers: any bytes give a value or
// a Status, never a crash; an accepted number is finite; what FrameReply /
// FrameCommand produce parses back to what went in.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "drivers/odrive/protocol.h"
#include "test/fuzz/fuzz_check.h"

using namespace samara::drivers::odrive;

namespace {

bool Printable(std::string_view s) {
  for (char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) return false;
  }
  return true;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  for (bool checksum : {false, true}) {
    samara::Result<Feedback> f = ParseFeedbackReply(line, checksum);
    if (f.ok()) FUZZ_CHECK(std::isfinite(f->position) && std::isfinite(f->velocity));
    samara::Result<double> d = ParseFloatReply(line, checksum);
    if (d.ok()) FUZZ_CHECK(std::isfinite(*d));
    (void)ParseIntegerReply(line, checksum);
    (void)ParseBoolReply(line, checksum);
    samara::Result<std::string_view> text = UnframeReply(line, checksum);
    if (text.ok()) FUZZ_CHECK(!text->empty());
  }

  // Device side: the emulator's parser must survive anything the host sends.
  samara::Result<Command> command = ParseCommandLine(line);
  if (command.ok()) FUZZ_CHECK(command->op != 0);

  // Round trips for text that could be a reply or a command body.
  const std::string_view t = Trim(line);
  if (!t.empty() && Printable(t) && t.find('*') == std::string_view::npos) {
    for (bool checksum : {false, true}) {
      const std::string framed = FrameReply(t, checksum);
      samara::Result<std::string_view> back = UnframeReply(framed, checksum);
      FUZZ_CHECK(back.ok() && *back == t);
    }
    if (t.find(';') == std::string_view::npos) {
      samara::Result<std::string> framed = FrameCommand(t, {.checksum = true, .comment = "fuzz"});
      if (framed.ok()) {
        samara::Result<Command> parsed = ParseCommandLine(*framed);
        // A body that is not a command word fails either way; a checksum
        // must never be the reason.
        if (!parsed.ok()) FUZZ_CHECK(parsed.status().code() != samara::StatusCode::kDataLoss);
        else FUZZ_CHECK(parsed->had_checksum);
      }
    }
  }
  return 0;
}
