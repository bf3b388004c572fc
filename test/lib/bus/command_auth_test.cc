// Authenticated commands: which commands the authenticator accepts, that a
// refused one changes nothing, the key file's checks, and the cost of one
// check.
#include "lib/bus/command_auth.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "samara/supply_command_t.hpp"
#include "samara/turntable_command_t.hpp"

namespace samara::bus {
namespace {

constexpr int64_t kNow = 1'700'000'000'000'000;
constexpr int64_t kSession = 0x1234'5678'9abc'def0;

CommandKey Key(char fill) { return *CommandKey::FromHex(std::string(64, fill)); }

CommandAuthSettings Settings() {
  CommandAuthSettings s;
  s.session_id = kSession;
  s.max_clock_skew_s = 0.1;
  s.command_timeout_s = 0.5;
  s.max_senders = 4;
  return s;
}

samara::turntable_command_t Command(int64_t sequence, int64_t utime = kNow, int64_t sender = 7,
                                    const CommandKey& key = Key('a')) {
  samara::turntable_command_t m{};
  m.utime = utime;
  m.rate_rad_per_s = 3.0;
  m.session_id = kSession;
  m.sender_id = sender;
  m.sequence = sequence;
  SignCommand(&m, key);
  return m;
}

TEST(CommandAuth, AcceptsAGoodMac) {
  CommandAuthenticator auth(Key('a'), Settings());
  EXPECT_TRUE(auth.Check(Command(1), kNow).ok());
  EXPECT_EQ(auth.accepted(), 1u);
  // receive_utime is set by consumers and outside the MAC.
  samara::turntable_command_t m = Command(2);
  m.receive_utime = kNow + 5;
  EXPECT_TRUE(auth.Check(m, kNow).ok());
}

TEST(CommandAuth, RefusesAnotherKey) {
  CommandAuthenticator auth(Key('a'), Settings());
  EXPECT_FALSE(auth.Check(Command(1, kNow, 7, Key('b')), kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kBadMac), 1u);
  samara::turntable_command_t unsigned_m = Command(2);
  for (auto& b : unsigned_m.mac) b = 0;
  EXPECT_FALSE(auth.Check(unsigned_m, kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kBadMac), 2u);
  EXPECT_EQ(auth.accepted(), 0u);
}

TEST(CommandAuth, RefusesAnyFlippedBit) {
  CommandAuthenticator auth(Key('a'), Settings());
  const samara::turntable_command_t good = Command(1);
  samara::turntable_command_t m = good;
  m.rate_rad_per_s = -30.0;  // the payload changed after signing
  EXPECT_FALSE(auth.Check(m, kNow).ok());
  m = good;
  m.mac[31] ^= 1;
  EXPECT_FALSE(auth.Check(m, kNow).ok());
  m = good;
  m.sequence ^= 1 << 20;
  EXPECT_FALSE(auth.Check(m, kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kBadMac), 3u);
  EXPECT_TRUE(auth.Check(good, kNow).ok());
}

TEST(CommandAuth, RefusesAnotherSession) {
  CommandAuthenticator auth(Key('a'), Settings());
  samara::turntable_command_t m = Command(1);
  m.session_id = kSession + 1;
  SignCommand(&m, Key('a'));
  EXPECT_FALSE(auth.Check(m, kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kWrongSession), 1u);
}

TEST(CommandAuth, RefusesAReplayAndOldSequences) {
  CommandAuthenticator auth(Key('a'), Settings());
  const samara::turntable_command_t m5 = Command(5);
  EXPECT_TRUE(auth.Check(m5, kNow).ok());
  EXPECT_FALSE(auth.Check(m5, kNow + 1000).ok());  // the same message again
  EXPECT_FALSE(auth.Check(Command(4, kNow + 2000), kNow + 2000).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kOldSequence), 2u);
  EXPECT_TRUE(auth.Check(Command(6, kNow + 3000), kNow + 3000).ok());
  // Another sender's sequence is its own.
  EXPECT_TRUE(auth.Check(Command(1, kNow + 3000, 8), kNow + 3000).ok());
}

TEST(CommandAuth, RefusesCommandsStampedAheadOrTooOld) {
  CommandAuthenticator auth(Key('a'), Settings());
  EXPECT_FALSE(auth.Check(Command(1, kNow + 3'600'000'000), kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kAheadOfClock), 1u);
  EXPECT_FALSE(auth.Check(Command(2, kNow - 600'000), kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kTooOld), 1u);
  // Within the skew and the timeout.
  EXPECT_TRUE(auth.Check(Command(3, kNow + 90'000), kNow).ok());
  EXPECT_TRUE(auth.Check(Command(4, kNow - 400'000), kNow).ok());
}

TEST(CommandAuth, ARefusedCommandChangesNothing) {
  CommandAuthenticator auth(Key('a'), Settings());
  // Stamped one hour ahead with a huge sequence: refused before its
  // sequence is looked at, so it cannot outrank what follows.
  EXPECT_FALSE(auth.Check(Command(1'000'000, kNow + 3'600'000'000), kNow).ok());
  EXPECT_TRUE(auth.Check(Command(1, kNow), kNow).ok());
  // A bad MAC with a high sequence changes nothing either.
  EXPECT_FALSE(auth.Check(Command(1'000'000, kNow, 7, Key('b')), kNow).ok());
  EXPECT_TRUE(auth.Check(Command(2, kNow), kNow).ok());
  EXPECT_EQ(auth.accepted(), 2u);
}

TEST(CommandAuth, SenderTableIsBoundedAndGivesUpSilentSenders) {
  CommandAuthenticator auth(Key('a'), Settings());  // 4 senders
  for (int64_t s = 1; s <= 4; ++s) EXPECT_TRUE(auth.Check(Command(1, kNow, s), kNow).ok());
  EXPECT_FALSE(auth.Check(Command(1, kNow, 99), kNow).ok());
  EXPECT_EQ(auth.refused(CommandRefusal::kTooManySenders), 1u);
  EXPECT_EQ(auth.senders(), 4u);
  // Once one sender has been silent for longer than the timeout, a new one
  // takes its place.
  const int64_t later = kNow + 600'000;
  for (int64_t s = 2; s <= 4; ++s) EXPECT_TRUE(auth.Check(Command(2, later, s), later).ok());
  EXPECT_TRUE(auth.Check(Command(1, later, 99), later).ok());
  EXPECT_EQ(auth.senders(), 4u);
}

TEST(CommandAuth, SignsSupplyCommandsToo) {
  CommandAuthenticator auth(Key('a'), Settings());
  samara::supply_command_t m{};
  m.utime = kNow;
  m.channel = 1;
  m.voltage_V = 2.0;
  m.current_limit_A = 1.0;
  m.output_on = true;
  m.session_id = kSession;
  m.sender_id = 3;
  m.sequence = 1;
  SignCommand(&m, Key('a'));
  EXPECT_TRUE(auth.Check(m, kNow).ok());
  m.sequence = 2;
  m.voltage_V = 4.0;  // not re-signed
  EXPECT_FALSE(auth.Check(m, kNow).ok());
}

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("samara_key_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text, mode_t mode) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    ::chmod(p.c_str(), mode);
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(KeyFile, LoadsAnOwnerOnlyKey) {
  const std::string hex(64, 'c');
  Result<CommandKey> k = CommandKey::Load(Write("k", hex + "\n", 0600));
  ASSERT_TRUE(k.ok()) << k.status().message();
  EXPECT_EQ(k->Hex(), hex);
  EXPECT_TRUE(CommandKey::Load(Write("k2", hex, 0400)).ok());
}

TEST_F(KeyFile, RefusesAKeyOthersCanRead) {
  const std::string p = Write("k", std::string(64, 'c') + "\n", 0644);
  Result<CommandKey> k = CommandKey::Load(p);
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.status().message().find(p), std::string::npos) << k.status().message();
  EXPECT_NE(k.status().message().find("chmod 600"), std::string::npos) << k.status().message();
  EXPECT_FALSE(CommandKey::Load(Write("k2", std::string(64, 'c') + "\n", 0610)).ok());
  EXPECT_FALSE(CommandKey::Load(Write("k3", std::string(64, 'c') + "\n", 0601)).ok());
}

TEST_F(KeyFile, RefusesMalformedKeysAndOtherFiles) {
  EXPECT_FALSE(CommandKey::Load(Write("short", std::string(63, 'c') + "\n", 0600)).ok());
  EXPECT_FALSE(CommandKey::Load(Write("long", std::string(65, 'c') + "\n", 0600)).ok());
  EXPECT_FALSE(CommandKey::Load(Write("nothex", std::string(63, 'c') + "g\n", 0600)).ok());
  EXPECT_FALSE(CommandKey::Load(Write("twonl", std::string(64, 'c') + "\n\n", 0600)).ok());
  EXPECT_FALSE(CommandKey::Load(Write("empty", "", 0600)).ok());
  EXPECT_FALSE(CommandKey::Load((dir_ / "missing").string()).ok());
  EXPECT_FALSE(CommandKey::Load(dir_.string()).ok());  // a folder
  const std::string target = Write("target", std::string(64, 'c') + "\n", 0600);
  std::filesystem::create_symlink(target, dir_ / "link");
  EXPECT_FALSE(CommandKey::Load((dir_ / "link").string()).ok());
}

TEST(CommandAuth, GeneratedKeysDiffer) {
  EXPECT_NE(CommandKey::Generate().Hex(), CommandKey::Generate().Hex());
  EXPECT_EQ(CommandKey::Generate().Hex().size(), 64u);
}

// Not a bound (the machine may be loaded): the figure for the report.
TEST(CommandAuth, MeasuresTheCostOfOneCheck) {
  CommandAuthSettings s = Settings();
  s.max_senders = 16;
  CommandAuthenticator auth(Key('a'), s);
  constexpr int kN = 20000;
  std::vector<samara::turntable_command_t> msgs;
  msgs.reserve(kN);
  for (int i = 0; i < kN; ++i) msgs.push_back(Command(i + 1));
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& m : msgs) ASSERT_TRUE(auth.Check(m, kNow).ok());
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / kN;
  std::printf("one command check (MAC, session, clock, sequence): %.2f us\n", us);
  RecordProperty("check_us", std::to_string(us));
}

}  // namespace
}  // namespace samara::bus
