#include "drivers/doctor/doctor.h"

#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "drivers/io/serial/pty.h"

namespace samara::doctor {
namespace {

io::Credentials Nobody() {
  return {.uid = 65534, .gid = 65534, .groups = {65534}, .name = "nobody"};
}

TEST(DeviceNodeTest, AnAccountWithoutRightsGetsTheFix) {
  auto pty = io::PtyPair::Open();
  ASSERT_TRUE(pty.ok()) << pty.status().ToString();
  const std::string path = pty->slave_path();
  // Readable and writable by its owner only: nobody else, whatever groups.
  ASSERT_EQ(::chmod(path.c_str(), 0600), 0);
  io::NodeAccess a = io::CheckNodeAccess(path, Nobody());
  EXPECT_EQ(a.verdict, io::NodeAccess::Verdict::kDenied);
  std::string fix = io::DescribeNodeProblem(a, Nobody());
  EXPECT_NE(fix.find("not readable and writable by nobody"), std::string::npos) << fix;
  EXPECT_NE(fix.find("datasets/udev/99-samara.rules"), std::string::npos) << fix;
  // Group dialout, mode 0660: the fix is the group (chown needs root).
  const group* dialout = ::getgrnam("dialout");
  if (dialout != nullptr && ::geteuid() == 0) {
    ASSERT_EQ(::chown(path.c_str(), ::geteuid(), dialout->gr_gid), 0);
    ASSERT_EQ(::chmod(path.c_str(), 0660), 0);
    a = io::CheckNodeAccess(path, Nobody());
    EXPECT_EQ(a.verdict, io::NodeAccess::Verdict::kDenied);
    fix = io::DescribeNodeProblem(a, Nobody());
    EXPECT_NE(fix.find("sudo usermod -aG dialout nobody"), std::string::npos) << fix;
    io::Credentials member = Nobody();
    member.groups.push_back(dialout->gr_gid);
    EXPECT_EQ(io::CheckNodeAccess(path, member).verdict, io::NodeAccess::Verdict::kOk);
  }
  // World-writable: anyone.
  ASSERT_EQ(::chmod(path.c_str(), 0666), 0);
  EXPECT_EQ(io::CheckNodeAccess(path, Nobody()).verdict, io::NodeAccess::Verdict::kOk);
  // uid 0 may open anything, as the kernel lets it.
  ASSERT_EQ(::chmod(path.c_str(), 0600), 0);
  io::Credentials root{.uid = 0, .gid = 0, .groups = {0}, .name = "root"};
  EXPECT_EQ(io::CheckNodeAccess(path, root).verdict, io::NodeAccess::Verdict::kOk);
}

TEST(DeviceNodeTest, MissingNodesAndFilesAreNamed) {
  io::NodeAccess a = io::CheckNodeAccess("/dev/samara-no-such-device");
  EXPECT_EQ(a.verdict, io::NodeAccess::Verdict::kMissing);
  EXPECT_NE(io::DescribeNodeProblem(a, Nobody()).find("plugged in"), std::string::npos);
  a = io::CheckNodeAccess("/etc/hostname");
  EXPECT_EQ(a.verdict, io::NodeAccess::Verdict::kNotADevice);
  EXPECT_EQ(io::Credentials::ForUser("65534")->uid, 65534u);
  EXPECT_EQ(io::Credentials::ForUser("samara-no-such-user").status().code(), StatusCode::kNotFound);
}

TEST(DoctorDeviceTest, APowerModuleOverUdpWithoutItsPeerFailsItsSettings) {
  auto rig = runtime::ParseRigFile(R"([rig]
name = "udp power"

[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 5.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.0
command_timeout_s = 0.5

[devices.power]
kind = "power"
uri = "powermod+udp://127.0.0.1:0"
)",
                                   "udp.toml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  DoctorOptions o;
  o.lcm_url = "memq://";
  const std::vector<Check> checks = RunDoctor(*rig, o);
  ASSERT_FALSE(checks.empty());
  EXPECT_EQ(checks[0].device, "power");
  EXPECT_EQ(checks[0].check, "settings");
  EXPECT_EQ(checks[0].status, Verdict::kFail);
  EXPECT_TRUE(checks[0].bad_input);
  EXPECT_NE(checks[0].message.find("setting 'peer'"), std::string::npos) << checks[0].message;
}

TEST(DoctorClockTest, SynchronizationMattersWhereHostsAreMerged) {
  const ClockState synced{
      .synchronized = true, .offset_s = 12e-6, .est_error_s = 40e-6, .max_error_s = 1e-3};
  const ClockState free_running{};
  Check c = ClassifyClock(synced, true);
  EXPECT_EQ(c.status, Verdict::kPass);
  EXPECT_NE(c.message.find("offset 12 µs"), std::string::npos) << c.message;
  c = ClassifyClock(free_running, true);
  EXPECT_EQ(c.status, Verdict::kWarn);
  EXPECT_NE(c.message.find("chrony"), std::string::npos) << c.message;
  EXPECT_EQ(ClassifyClock(free_running, false).status, Verdict::kPass);
  EXPECT_EQ(ClassifyClock(Result<ClockState>(UnavailableError("no adjtimex")), true).status,
            Verdict::kWarn);
  // This host's own state reads (whatever it is).
  EXPECT_TRUE(ReadClockState().ok());
}

TEST(DoctorLcmTest, UrlsAndTheInProcessSelfTest) {
  auto u = ParseLcmUrl("udpm://239.255.76.67:7667?ttl=0");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->group, "239.255.76.67");
  EXPECT_EQ(u->port, 7667);
  EXPECT_EQ(u->ttl, 0);
  EXPECT_EQ(ParseLcmUrl("udpm://239.255.76.67:7667?ttl=1")->ttl, 1);
  EXPECT_FALSE(ParseLcmUrl("udpm://239.255.76.67:x").ok());
  EXPECT_FALSE(ParseLcmUrl("udpm://239.255.76.67:7667?ttl=300").ok());
  EXPECT_FALSE(ParseLcmUrl("239.255.76.67").ok());
  std::vector<Check> memq = CheckLcm("memq://", std::chrono::milliseconds(500));
  ASSERT_EQ(memq.size(), 1u);
  EXPECT_EQ(memq[0].check, "self-test");
  EXPECT_EQ(memq[0].status, Verdict::kPass) << memq[0].message;
}

// The facility is the private namespace scripts/netns-run.sh makes (only
// a loopback, with the multicast route on it). Where it is missing the test
// says so; where it is there, every check must pass: a FAIL is a failure.
TEST(DoctorLcmTest, MulticastSelfTestOnThisHost) {
  const char* in_netns = std::getenv("SAMARA_IN_NETNS");
  if (in_netns == nullptr || std::string(in_netns) != "1") {
    GTEST_SKIP() << "not inside scripts/netns-run.sh's network namespace, so the host's "
                    "multicast route is unknown";
  }
  std::vector<Check> udpm =
      CheckLcm("udpm://239.255.76.67:7667?ttl=0", std::chrono::milliseconds(1000));
  ASSERT_EQ(udpm.size(), 3u);
  for (const Check& c : udpm) EXPECT_EQ(c.status, Verdict::kPass) << c.check << ": " << c.message;
  EXPECT_EQ(udpm[0].check, "route");
  EXPECT_NE(udpm[0].message.find("received on lo"), std::string::npos) << udpm[0].message;
}

TEST(DoctorLcmTest, TheRouteLookupNamesTheInterface) {
  auto lo = RouteInterface("127.0.0.1");
  ASSERT_TRUE(lo.ok()) << lo.status().ToString();
  EXPECT_EQ(*lo, "lo");
  EXPECT_EQ(RouteInterface("not an address").status().code(), StatusCode::kInvalidArgument);
  const char* in_netns = std::getenv("SAMARA_IN_NETNS");
  if (in_netns != nullptr && std::string(in_netns) == "1") {
    // Only loopback here: the group goes to lo, anything else nowhere.
    auto group = RouteInterface("239.255.76.67");
    ASSERT_TRUE(group.ok()) << group.status().ToString();
    EXPECT_EQ(*group, "lo");
    EXPECT_FALSE(RouteInterface("192.0.2.1").ok());
  }
}

}  // namespace
}  // namespace samara::doctor
