#include "drivers/io/serial/serial_port.h"

#include <chrono>
#include <cstring>
#include <thread>
#include <vector>
#include <string>

#include <gtest/gtest.h>

#include "drivers/io/serial/line_splitter.h"
#include "drivers/io/serial/pty.h"

namespace samara::io {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> SplitAll(LineSplitter& s) {
  std::vector<std::string> out;
  for (;;) {
    auto l = s.Next();
    EXPECT_TRUE(l.ok());
    if (!l.ok() || !l->has_value()) return out;
    out.push_back(**l);
  }
}

TEST(LineSplitterTest, AcceptsLfCrAndCrLf) {
  LineSplitter s;
  s.Feed("a\nb\rc\r\nd\n\ne");
  EXPECT_EQ(SplitAll(s), (std::vector<std::string>{"a", "b", "c", "d", ""}));
  EXPECT_EQ(s.buffered(), 1u);
  s.Feed("\r");
  EXPECT_EQ(SplitAll(s), (std::vector<std::string>{"e"}));
  // The LF of a CR LF split across two reads does not make an empty line.
  s.Feed("\nf\n");
  EXPECT_EQ(SplitAll(s), (std::vector<std::string>{"f"}));
}

TEST(LineSplitterTest, OverlongLineIsAnErrorThenResynchronizes) {
  LineSplitter s(4);
  s.Feed("abcdefgh");
  auto l = s.Next();
  EXPECT_EQ(l.status().code(), StatusCode::kOutOfRange);
  s.Feed("ij\nok\n");
  EXPECT_EQ(SplitAll(s), (std::vector<std::string>{"ok"}));
  s.Feed("toolong\n");
  EXPECT_EQ(s.Next().status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(SplitAll(s), (std::vector<std::string>{}));
}

TEST(SerialPortTest, BaudRatesFromNumbers) {
  for (int baud : {2400, 9600, 19200, 57600, 115200}) EXPECT_TRUE(IsSupportedBaud(baud)) << baud;
  EXPECT_FALSE(IsSupportedBaud(12345));
  EXPECT_FALSE(IsSupportedBaud(0));
}

TEST(SerialPortTest, TalksToAnEmulatorOverAPty) {
  auto pty = PtyPair::Open();
  ASSERT_TRUE(pty.ok()) << pty.status().ToString();
  ASSERT_EQ(pty->slave_path().rfind("/dev/pts/", 0), 0u);
  for (int baud : {2400, 9600, 57600, 115200}) {
    SerialOptions opts;
    opts.baud = baud;
    auto port = SerialPort::Open(pty->slave_path(), opts);
    ASSERT_TRUE(port.ok()) << baud << ": " << port.status().ToString();
    ASSERT_TRUE(port->SetBaud(baud).ok());
  }
  auto port = SerialPort::Open(pty->slave_path());
  ASSERT_TRUE(port.ok());

  // Query → reply, with the binary bytes that a cooked tty would mangle.
  ASSERT_TRUE(port->WriteAll(std::string_view("VOUT1?\n"), 1s).ok());
  auto q = pty->master().ReadLine(1s);
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  EXPECT_EQ(*q, "VOUT1?");
  ASSERT_TRUE(pty->master().WriteAll(std::string_view("12.000V\r\n0.5\r1\n"), 1s).ok());
  auto a = port->ReadLine(1s);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(*a, "12.000V");
  EXPECT_EQ(*port->ReadLine(1s), "0.5");
  EXPECT_EQ(*port->ReadLine(1s), "1");

  const uint8_t binary[] = {0x00, 0x03, '\r', 0x11, 0x13, 0xFF, '\n'};
  ASSERT_TRUE(pty->master().WriteAll(binary, 1s).ok());
  uint8_t got[sizeof(binary)];
  ASSERT_TRUE(port->ReadExact(got, 1s).ok());
  EXPECT_EQ(0, std::memcmp(got, binary, sizeof(binary)));
}

TEST(SerialPortTest, ReadTimesOutAndFlushDropsStaleBytes) {
  auto pty = PtyPair::Open();
  ASSERT_TRUE(pty.ok());
  auto port = SerialPort::Open(pty->slave_path());
  ASSERT_TRUE(port.ok());
  uint8_t buf[8];
  EXPECT_EQ(port->Read(buf, 20ms).status().code(), StatusCode::kDeadlineExceeded);
  EXPECT_EQ(port->ReadLine(20ms).status().code(), StatusCode::kDeadlineExceeded);

  // A stale partial line plus a stale full line, then the real reply.
  ASSERT_TRUE(pty->master().WriteAll(std::string_view("stale\nhalf"), 1s).ok());
  // Let the bytes reach the slave's queue, then take part of them into the
  // line buffer so both the kernel and the user-space buffer hold stale data.
  auto stale = port->ReadLine(1s);
  ASSERT_TRUE(stale.ok());
  EXPECT_EQ(*stale, "stale");
  std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(port->FlushInput().ok());
  ASSERT_TRUE(pty->master().WriteAll(std::string_view("fresh\n"), 1s).ok());
  auto line = port->ReadLine(1s);
  ASSERT_TRUE(line.ok());
  EXPECT_EQ(*line, "fresh");
}

TEST(SerialPortTest, ReadMixesWithLinesWithoutLosingBytes) {
  auto pty = PtyPair::Open();
  ASSERT_TRUE(pty.ok());
  auto port = SerialPort::Open(pty->slave_path());
  ASSERT_TRUE(port.ok());
  ASSERT_TRUE(pty->master().WriteAll(std::string_view("line\nraw"), 1s).ok());
  std::this_thread::sleep_for(10ms);
  EXPECT_EQ(*port->ReadLine(1s), "line");
  uint8_t buf[3];
  ASSERT_TRUE(port->ReadExact(buf, 1s).ok());
  EXPECT_EQ(std::string(reinterpret_cast<char*>(buf), 3), "raw");
}

TEST(SerialPortTest, ClosedOtherEndIsUnavailable) {
  auto pty = PtyPair::Open();
  ASSERT_TRUE(pty.ok());
  {
    auto port = SerialPort::Open(pty->slave_path());
    ASSERT_TRUE(port.ok());
  }
  pty->CloseSlave();
  uint8_t buf[4];
  EXPECT_EQ(pty->master().Read(buf, 200ms).status().code(), StatusCode::kUnavailable);
}

TEST(SerialPortTest, MissingDeviceIsNotFoundAndBadBaudInvalid) {
  EXPECT_EQ(SerialPort::Open("/dev/does-not-exist-samara").status().code(), StatusCode::kNotFound);
  auto pty = PtyPair::Open();
  ASSERT_TRUE(pty.ok());
  SerialOptions opts;
  opts.baud = 12345;
  EXPECT_EQ(SerialPort::Open(pty->slave_path(), opts).status().code(),
            StatusCode::kInvalidArgument);
  opts.baud = 9600;
  opts.data_bits = 9;
  EXPECT_EQ(SerialPort::Open(pty->slave_path(), opts).status().code(),
            StatusCode::kInvalidArgument);
  // A regular file is not a terminal.
  EXPECT_EQ(SerialPort::Open("/dev/null").status().code(), StatusCode::kUnavailable);
}

}  // namespace
}  // namespace samara::io
