// The event-log reader must survive any file: it returns good events,
// counts the rest, and accounts for every byte.
#include <cstdio>
#include <cstdlib>

#include "lib/logio/event_log.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::FILE* f = fmemopen(const_cast<uint8_t*>(data), size, "rb");
  if (f == nullptr) return 0;
  auto reader = samara::logio::EventLogReader::FromStream(f, "fuzz");
  samara::logio::LogEvent e;
  uint64_t event_bytes = 0;
  for (;;) {
    auto more = reader->Next(&e);
    if (!more.ok() || !*more) break;
    if (e.channel.empty() || e.channel.size() >= samara::logio::kMaxChannelLength) std::abort();
    event_bytes += samara::logio::kEventHeaderBytes + e.channel.size() + e.data.size();
  }
  if (event_bytes + reader->stats().skipped_bytes != size) std::abort();
  std::fclose(f);
  return 0;
}
