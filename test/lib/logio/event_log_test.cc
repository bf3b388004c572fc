#include "lib/logio/event_log.h"

#include <lcm/lcm.h>

#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "lib/bus/lcm_bus.h"
#include "test/lib/logio/test_util.h"

namespace samara::logio {
namespace {

namespace fs = std::filesystem;
using testing::Child;
using testing::MakeTempDir;
using testing::ReadAll;
using testing::WriteAll;

struct Expected {
  std::string channel;
  int64_t timestamp_us;
  std::vector<uint8_t> data;
};

// Ten events of varied sizes (fixed seed 7: channel and payload bytes).
std::vector<Expected> SampleEvents(int n = 10) {
  std::mt19937_64 rng(7);
  std::vector<Expected> out;
  for (int i = 0; i < n; ++i) {
    Expected e;
    e.channel = "CHAN_" + std::to_string(i % 3);
    e.timestamp_us = 1'700'000'000'000'000 + 1000 * i;
    e.data.resize(static_cast<size_t>(i * 17 + (i == 4 ? 0 : 5)));
    for (auto& b : e.data) b = static_cast<uint8_t>(rng());
    out.push_back(std::move(e));
  }
  return out;
}

void WriteEvents(const fs::path& p, const std::vector<Expected>& events) {
  auto w = EventLogWriter::Create(p.string(), true);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  for (const Expected& e : events) {
    ASSERT_TRUE((*w)->Write(e.channel, e.timestamp_us, e.data.data(), e.data.size()).ok());
  }
  ASSERT_TRUE((*w)->Close().ok());
}

std::vector<LogEvent> ReadEvents(const fs::path& p, ReadStats* stats = nullptr) {
  auto r = EventLogReader::Open(p.string());
  EXPECT_TRUE(r.ok());
  std::vector<LogEvent> out;
  if (!r.ok()) return out;
  LogEvent e;
  for (;;) {
    Result<bool> more = (*r)->Next(&e);
    EXPECT_TRUE(more.ok());
    if (!more.ok() || !*more) break;
    out.push_back(e);
  }
  if (stats != nullptr) *stats = (*r)->stats();
  return out;
}

// Byte offset of event i in a file written by WriteEvents.
size_t OffsetOf(const std::vector<Expected>& events, size_t i) {
  size_t off = 0;
  for (size_t k = 0; k < i; ++k) off += kEventHeaderBytes + events[k].channel.size() + events[k].data.size();
  return off;
}

class EventLogTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir("evlog"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(EventLogTest, RoundTrip) {
  auto events = SampleEvents();
  WriteEvents(dir_ / "a.log", events);
  ReadStats stats;
  auto got = ReadEvents(dir_ / "a.log", &stats);
  ASSERT_EQ(got.size(), events.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].event_number, static_cast<int64_t>(i));
    EXPECT_EQ(got[i].timestamp_us, events[i].timestamp_us);
    EXPECT_EQ(got[i].channel, events[i].channel);
    EXPECT_EQ(got[i].data, events[i].data);
  }
  EXPECT_EQ(stats.corrupt_events, 0u);
  EXPECT_EQ(stats.skipped_bytes, 0u);
  EXPECT_FALSE(stats.truncated_tail);
  EXPECT_TRUE(stats.warnings.empty());
  EXPECT_TRUE(LooksLikeEventLog((dir_ / "a.log").string()));
}

// Temporary and log files are new files made with O_EXCL|O_NOFOLLOW: a
// link planted at the path is refused whether or not the caller replaces,
// and the file it points to is never written.
TEST_F(EventLogTest, ALinkPlantedAtThePathIsRefusedNotFollowed) {
  WriteAll(dir_ / "precious", {1, 2, 3});
  fs::create_symlink(dir_ / "precious", dir_ / "out.lcm.tmp-1");
  fs::create_symlink(dir_ / "nowhere", dir_ / "dangling.lcm");
  for (bool overwrite : {false, true}) {
    for (const char* name : {"out.lcm.tmp-1", "dangling.lcm"}) {
      auto w = EventLogWriter::Create((dir_ / name).string(), overwrite);
      ASSERT_FALSE(w.ok()) << name;
      EXPECT_EQ(w.status().code(), StatusCode::kInvalidArgument) << w.status().ToString();
      EXPECT_NE(w.status().message().find("is a symbolic link"), std::string::npos)
          << w.status().message();
    }
  }
  EXPECT_EQ(ReadAll(dir_ / "precious"), (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
  // Replacing a regular file still works (a new file under the old name),
  // and a name that is not a regular file is not replaced.
  WriteAll(dir_ / "old.lcm", {9});
  auto w = EventLogWriter::Create((dir_ / "old.lcm").string(), true);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  ASSERT_TRUE((*w)->Close().ok());
  EXPECT_TRUE(ReadAll(dir_ / "old.lcm").empty());
  EXPECT_EQ(EventLogWriter::Create((dir_ / "old.lcm").string(), false).status().code(),
            StatusCode::kFailedPrecondition);
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(EventLogWriter::Create((dir_ / "fifo").string(), true).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(fs::is_fifo(dir_ / "fifo"));
}

TEST_F(EventLogTest, EmptyFileHasNoEvents) {
  WriteAll(dir_ / "empty.log", {});
  ReadStats stats;
  EXPECT_TRUE(ReadEvents(dir_ / "empty.log", &stats).empty());
  EXPECT_TRUE(stats.warnings.empty());
  EXPECT_FALSE(LooksLikeEventLog((dir_ / "empty.log").string()));
}

TEST_F(EventLogTest, MissingFileIsNotFound) {
  auto r = EventLogReader::Open((dir_ / "nope.log").string());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

TEST_F(EventLogTest, GarbagePrefixIsSkipped) {
  auto events = SampleEvents();
  WriteEvents(dir_ / "a.log", events);
  std::vector<uint8_t> bytes = ReadAll(dir_ / "a.log");
  // 1000 garbage bytes (seed 11), with a lone partial sync word inside.
  std::mt19937_64 rng(11);
  std::vector<uint8_t> garbage(1000);
  for (auto& b : garbage) b = static_cast<uint8_t>(rng());
  garbage[500] = 0xED;
  garbage[501] = 0xA1;
  bytes.insert(bytes.begin(), garbage.begin(), garbage.end());
  WriteAll(dir_ / "g.log", bytes);
  ReadStats stats;
  auto got = ReadEvents(dir_ / "g.log", &stats);
  ASSERT_EQ(got.size(), events.size());
  EXPECT_EQ(got[0].data, events[0].data);
  EXPECT_EQ(stats.corrupt_events, 1u);
  EXPECT_EQ(stats.skipped_bytes, 1000u);
  EXPECT_FALSE(stats.warnings.empty());
}

TEST_F(EventLogTest, TruncatedTailIsSkippedAtEveryCut) {
  auto events = SampleEvents();
  WriteEvents(dir_ / "a.log", events);
  const std::vector<uint8_t> bytes = ReadAll(dir_ / "a.log");
  const size_t last = OffsetOf(events, events.size() - 1);
  for (size_t cut = last + 1; cut < bytes.size(); ++cut) {
    WriteAll(dir_ / "t.log", std::vector<uint8_t>(bytes.begin(), bytes.begin() + cut));
    ReadStats stats;
    auto got = ReadEvents(dir_ / "t.log", &stats);
    ASSERT_EQ(got.size(), events.size() - 1) << "cut at " << cut;
    EXPECT_TRUE(stats.truncated_tail) << "cut at " << cut;
    EXPECT_EQ(stats.corrupt_events, 0u) << "cut at " << cut;
    EXPECT_EQ(stats.skipped_bytes, cut - last);
    ASSERT_EQ(stats.warnings.size(), 1u);
    EXPECT_NE(stats.warnings[0].find("cut short"), std::string::npos);
  }
}

TEST_F(EventLogTest, CorruptMiddleEventsAreCountedAndSkipped) {
  auto events = SampleEvents();
  WriteEvents(dir_ / "a.log", events);
  const std::vector<uint8_t> good = ReadAll(dir_ / "a.log");
  const size_t at = OffsetOf(events, 5);
  struct Case {
    const char* what;
    size_t offset;
    std::vector<uint8_t> bytes;
  };
  const std::vector<Case> cases = {
      {"sync word", at, {0x00}},
      {"zero channel length", at + 20, {0, 0, 0, 0}},
      {"channel length 1000", at + 20, {0, 0, 0x03, 0xE8}},
      {"data length past the end", at + 24, {0x00, 0xFF, 0xFF, 0xFF}},
      {"data length over the limit", at + 24, {0xFF, 0xFF, 0xFF, 0xFF}},
  };
  for (const Case& c : cases) {
    std::vector<uint8_t> bytes = good;
    std::copy(c.bytes.begin(), c.bytes.end(), bytes.begin() + static_cast<std::ptrdiff_t>(c.offset));
    WriteAll(dir_ / "c.log", bytes);
    ReadStats stats;
    auto got = ReadEvents(dir_ / "c.log", &stats);
    ASSERT_EQ(got.size(), events.size() - 1) << c.what;
    EXPECT_EQ(got[5].data, events[6].data) << c.what;
    EXPECT_EQ(stats.corrupt_events, 1u) << c.what;
    EXPECT_FALSE(stats.truncated_tail) << c.what;
  }
}

TEST_F(EventLogTest, GarbageBetweenAndAfterEvents) {
  auto events = SampleEvents(4);
  WriteEvents(dir_ / "a.log", events);
  std::vector<uint8_t> bytes = ReadAll(dir_ / "a.log");
  const std::vector<uint8_t> junk = {'j', 'u', 'n', 'k', 0xED, 0xA1};
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(OffsetOf(events, 2)), junk.begin(), junk.end());
  bytes.insert(bytes.end(), {1, 2, 3, 4, 5, 6, 7});
  WriteAll(dir_ / "j.log", bytes);
  ReadStats stats;
  auto got = ReadEvents(dir_ / "j.log", &stats);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(stats.corrupt_events, 2u);
  EXPECT_EQ(stats.skipped_bytes, junk.size() + 7);
}

TEST_F(EventLogTest, ManyEventsStreamAcrossReadChunks) {
  // ~6 MB: events straddle the pages of the mapping (and, streamed, the
  // reader's refills; see MappedStreamedAndViewReadsAgree).
  std::vector<Expected> events;
  for (int i = 0; i < 3000; ++i) {
    events.push_back({"BIG", i, std::vector<uint8_t>(static_cast<size_t>(1000 + i % 1500), static_cast<uint8_t>(i))});
  }
  WriteEvents(dir_ / "big.log", events);
  auto got = ReadEvents(dir_ / "big.log");
  ASSERT_EQ(got.size(), events.size());
  for (size_t i = 0; i < got.size(); i += 97) EXPECT_EQ(got[i].data, events[i].data);
}

// Open() maps a regular file; a stream (a pipe, fmemopen) is read in
// chunks. Both paths, copying or not, give the same events and the same
// account of what they skipped.
TEST_F(EventLogTest, MappedStreamedAndViewReadsAgree) {
  std::vector<Expected> events;
  for (int i = 0; i < 3000; ++i) {
    events.push_back(
        {"CH" + std::to_string(i % 5), i,
         std::vector<uint8_t>(static_cast<size_t>(1000 + i % 1500), static_cast<uint8_t>(i))});
  }
  WriteEvents(dir_ / "big.log", events);
  std::vector<uint8_t> bytes = ReadAll(dir_ / "big.log");
  const std::vector<uint8_t> junk = {'j', 'u', 'n', 'k', 0xED, 0xA1};
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(OffsetOf(events, 1234)), junk.begin(),
               junk.end());
  bytes.resize(bytes.size() - 100);  // the last event cut short
  WriteAll(dir_ / "big.log", bytes);

  ReadStats mapped_stats;
  auto mapped = ReadEvents(dir_ / "big.log", &mapped_stats);
  std::FILE* f = std::fopen((dir_ / "big.log").c_str(), "rb");
  ASSERT_NE(f, nullptr);
  auto streamed_reader = EventLogReader::FromStream(f, "big.log");
  std::vector<LogEvent> streamed;
  LogEventView view;
  for (;;) {
    Result<bool> more = streamed_reader->Next(&view);
    ASSERT_TRUE(more.ok());
    if (!*more) break;
    streamed.push_back({view.event_number, view.timestamp_us, std::string(view.channel),
                        std::vector<uint8_t>(view.data, view.data + view.size)});
  }
  const ReadStats streamed_stats = streamed_reader->stats();
  std::fclose(f);
  ASSERT_EQ(mapped.size(), events.size() - 1);
  ASSERT_EQ(streamed.size(), mapped.size());
  for (size_t i = 0; i < mapped.size(); ++i) {
    ASSERT_EQ(mapped[i].channel, streamed[i].channel) << i;
    ASSERT_EQ(mapped[i].data, streamed[i].data) << i;
    ASSERT_EQ(mapped[i].timestamp_us, streamed[i].timestamp_us) << i;
  }
  EXPECT_EQ(mapped[1500].data, events[1500].data);
  EXPECT_EQ(mapped_stats.corrupt_events, 1u);
  EXPECT_EQ(streamed_stats.corrupt_events, 1u);
  EXPECT_EQ(mapped_stats.skipped_bytes, streamed_stats.skipped_bytes);
  EXPECT_TRUE(mapped_stats.truncated_tail);
  EXPECT_TRUE(streamed_stats.truncated_tail);
}

TEST_F(EventLogTest, WriterRefusesToOverwriteAndReportsBadDirs) {
  WriteEvents(dir_ / "a.log", SampleEvents(1));
  auto again = EventLogWriter::Create((dir_ / "a.log").string(), false);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(again.status().message().find("--force"), std::string::npos);
  EXPECT_EQ(ReadEvents(dir_ / "a.log").size(), 1u);  // untouched
  auto missing = EventLogWriter::Create((dir_ / "no" / "such" / "dir.log").string(), false);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  auto dir = EventLogWriter::Create(dir_.string(), true);
  EXPECT_FALSE(dir.ok());
}

TEST_F(EventLogTest, FlushedDataIsReadableWhileTheWriterIsOpen) {
  // What a crash leaves: everything up to the last Flush() is on disk.
  auto w = EventLogWriter::Create((dir_ / "open.log").string(), false);
  ASSERT_TRUE(w.ok());
  const uint8_t payload[3] = {1, 2, 3};
  for (int i = 0; i < 5; ++i) ASSERT_TRUE((*w)->Write("X", i, payload, 3).ok());
  ASSERT_TRUE((*w)->Flush().ok());
  EXPECT_EQ(ReadEvents(dir_ / "open.log").size(), 5u);
}

// --- Interop with the LCM tools, over host-only multicast. ---

std::string Url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }

TEST_F(EventLogTest, ReadsWhatLcmLoggerWrote) {
  // The tool found at configure time (Debian's before PATH's), named in
  // the test output and the XML report.
  std::printf("lcm-logger: %s (%s)\n", LCM_LOGGER_PATH, LCM_LOGGER_VERSION);
  RecordProperty("lcm_logger", std::string(LCM_LOGGER_PATH) + " (" + LCM_LOGGER_VERSION + ")");
  const fs::path log = dir_ / "lcm-logger.log";
  const std::string url = Url(7691);
  // In a process group of its own, stopped as Ctrl-C stops it: pip's
  // lcm-logger (LCM 1.5) is a Python script whose subprocess.call() answers
  // SIGINT by SIGKILLing the real logger, so a signal to the script alone
  // lost what the logger had not flushed yet (the last event: 199 of 200).
  Child logger(
      {LCM_LOGGER_PATH, "-q", "-f", "--flush-interval=10", "--lcm-url=" + url, log.string()}, "",
      "", /*own_process_group=*/true);
  ASSERT_TRUE(logger.started());
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  lcm_t* lcm = bus.raw().getUnderlyingLCM();
  // Probe until lcm-logger has written something: then it is subscribed.
  const uint8_t probe = 0;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::error_code ec;
  while ((!fs::exists(log, ec) || fs::file_size(log, ec) == 0) &&
         std::chrono::steady_clock::now() < deadline) {
    lcm_publish(lcm, "PROBE", &probe, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(fs::file_size(log, ec), 0u) << "lcm-logger did not start";
  auto events = SampleEvents(200);
  // lcm-logger flushes only when it writes an event past its flush
  // interval, so probes go on until the file holds what was sent.
  auto on_disk = [&] {
    size_t n = 0;
    for (const LogEvent& e : ReadEvents(log)) n += e.channel != "PROBE";
    return n;
  };
  auto wait_on_disk = [&](size_t n) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (on_disk() < n && std::chrono::steady_clock::now() < until) {
      lcm_publish(lcm, "PROBE", &probe, 1);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  // In batches of 10, each on disk before the next: lcm-logger's LCM queue
  // holds 30 messages and drops silently when its thread stalls, which a
  // loaded CI machine makes likely (15 of 200 lost with 2 ms pacing).
  constexpr size_t kBatch = 10;
  for (size_t i = 0; i < events.size(); ++i) {
    std::vector<uint8_t> data = events[i].data;
    data.insert(data.begin(), static_cast<uint8_t>(i));  // an id, as the payload may be empty
    ASSERT_EQ(lcm_publish(lcm, events[i].channel.c_str(), data.data(), static_cast<unsigned>(data.size())), 0);
    if ((i + 1) % kBatch == 0) wait_on_disk(i + 1);
  }
  wait_on_disk(events.size());
  logger.SignalGroup(SIGINT);
  logger.Wait();
  ReadStats stats;
  auto got = ReadEvents(log, &stats);
  std::vector<LogEvent> test_events;
  for (auto& e : got) {
    if (e.channel != "PROBE") test_events.push_back(e);
  }
  ASSERT_EQ(test_events.size(), events.size());
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(test_events[i].channel, events[i].channel);
    ASSERT_FALSE(test_events[i].data.empty());
    EXPECT_EQ(test_events[i].data[0], static_cast<uint8_t>(i));
    EXPECT_EQ(std::vector<uint8_t>(test_events[i].data.begin() + 1, test_events[i].data.end()), events[i].data);
    if (i > 0) EXPECT_GE(test_events[i].timestamp_us, test_events[i - 1].timestamp_us);
  }
  EXPECT_EQ(stats.corrupt_events, 0u);
}

TEST_F(EventLogTest, LcmLogplayerReplaysOurLog) {
  std::printf("lcm-logplayer: %s (%s)\n", LCM_LOGPLAYER_PATH, LCM_LOGPLAYER_VERSION);
  RecordProperty("lcm_logplayer",
                 std::string(LCM_LOGPLAYER_PATH) + " (" + LCM_LOGPLAYER_VERSION + ")");
  const fs::path log = dir_ / "samara.log";
  auto events = SampleEvents(100);
  for (size_t i = 0; i < events.size(); ++i) {
    events[i].data.insert(events[i].data.begin(), static_cast<uint8_t>(i));
    // 2 ms apart: lcm-logplayer republishes through its own 30-message LCM
    // queue, which overflows (silently) at a few kHz on a busy machine.
    events[i].timestamp_us = 1'700'000'000'000'000 + 2000 * static_cast<int64_t>(i);
  }
  // lcm-logplayer 1.3.1 exits at the end of the file before publishing its
  // last event or two: trailing padding events carry that loss.
  std::vector<Expected> padded = events;
  for (int i = 0; i < 5; ++i) padded.push_back({"PAD", events.back().timestamp_us + 2000 * (i + 1), {}});
  WriteEvents(log, padded);
  const std::string url = Url(7692);
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  std::vector<Expected> received;
  // LCM's default 30-message queue drops the newest silently: raise it.
  lcm_subscription_t* sub = lcm_subscribe(
      bus.raw().getUnderlyingLCM(), ".*",
      [](const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
        auto* out = static_cast<std::vector<Expected>*>(user);
        if (std::string(channel) == "PAD") return;
        const auto* d = static_cast<const uint8_t*>(rbuf->data);
        out->push_back({channel, rbuf->recv_utime, std::vector<uint8_t>(d, d + rbuf->data_size)});
      },
      &received);
  lcm_subscription_set_queue_capacity(sub, 10000);
  Child player({LCM_LOGPLAYER_PATH, "--lcm-url=" + url, log.string()}, "", "",
               /*own_process_group=*/true);
  ASSERT_TRUE(player.started());
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (received.size() < events.size() && std::chrono::steady_clock::now() < deadline) {
    (void)bus.HandleFor(50);
  }
  EXPECT_EQ(player.Wait(), 0);
  ASSERT_EQ(received.size(), events.size());
  for (size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(received[i].channel, events[i].channel);
    EXPECT_EQ(received[i].data, events[i].data);
  }
}

}  // namespace
}  // namespace samara::logio
