// One URL carries one rig: the presence check hears another session (and
// names it), an unannounced publisher of rig channels, and lets commanders
// and memq:// through; its window is as long as documented.
#include <atomic>
#include <chrono>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/runtime/runtime.h"
#include "drivers/runtime/session.h"
#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/tachometer_t.hpp"

namespace samara::runtime {
namespace {

using Clock = std::chrono::steady_clock;

std::string Url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// Publishes `fn` every period on its own LCM instance (another process, as
// far as the bus under test can tell) until destroyed.
class Publisher {
 public:
  template <typename Fn>
  Publisher(const std::string& url, std::chrono::milliseconds period, Fn fn) : lcm_(url) {
    thread_ = std::thread([this, period, fn] {
      while (running_) {
        fn(lcm_);
        std::this_thread::sleep_for(period);
      }
    });
  }
  ~Publisher() {
    running_ = false;
    thread_.join();
  }

 private:
  lcm::LCM lcm_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

samara::session_info_t OtherSession() {
  samara::session_info_t m;
  m.utime = 1;
  m.session_id = 0x1234567890abcdef;
  m.software_version = "samara-bench 0.0.1 (git test)";
  m.hostname = "benchhost";
  m.pid = 4242;
  m.command = "drive";
  m.rig_name = "other_rig";
  m.rig_file_name = "rigs/other.toml";
  return m;
}

TEST(Session, RigChannelsAreEverySamaraChannelButCommandsAndLogInfo) {
  EXPECT_TRUE(IsRigChannel(channels::kForceTorque));
  EXPECT_TRUE(IsRigChannel(channels::kTurntableState));
  EXPECT_TRUE(IsRigChannel(channels::kRunMarker));
  EXPECT_TRUE(IsRigChannel(channels::kSession));
  EXPECT_TRUE(IsRigChannel(channels::kDeviceStatus));
  EXPECT_FALSE(IsRigChannel(channels::kTurntableCommand));
  EXPECT_FALSE(IsRigChannel(channels::kSupplyCommand));
  EXPECT_FALSE(IsRigChannel(channels::kLogInfo));
  EXPECT_FALSE(IsRigChannel("LCM_SELF_TEST"));
  EXPECT_FALSE(IsRigChannel("OTHER_FT"));
}

TEST(Session, IdsAreRandomPositiveAndNeverZero) {
  std::set<int64_t> ids;
  for (int i = 0; i < 100; ++i) {
    const int64_t id = NewSessionId();
    EXPECT_GT(id, 0);
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 100u);
}

TEST(Session, QuietUrlPassesAfterTheWindow) {
  bus::LcmBus bus(Url(7751));
  ASSERT_TRUE(bus.ok()) << bus.status().ToString();
  const auto t0 = Clock::now();
  EXPECT_TRUE(CheckUrlIsFree(&bus, {}).ok());
  const double s = Seconds(t0);
  EXPECT_GE(s, kPresenceWindowS);
  EXPECT_LT(s, kPresenceWindowS + 0.5);
}

TEST(Session, MemqNeedsNoWindow) {
  bus::LcmBus bus("memq://");
  const auto t0 = Clock::now();
  EXPECT_TRUE(CheckUrlIsFree(&bus, {}).ok());
  EXPECT_LT(Seconds(t0), 0.05);
}

TEST(Session, AnotherSessionIsRefusedByNameAsSoonAsItIsHeard) {
  const std::string url = Url(7752);
  bus::LcmBus bus(url);
  Publisher other(url, std::chrono::milliseconds(400), [](lcm::LCM& l) {
    samara::session_info_t m = OtherSession();
    l.publish(channels::kSession, &m);
  });
  const auto t0 = Clock::now();
  const Status s = CheckUrlIsFree(&bus, {});
  EXPECT_LT(Seconds(t0), kPresenceWindowS);  // named: no need to wait the window out
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find(url + " already carries a rig: rig 'other_rig' (rigs/other.toml) on host benchhost, "
                                   "pid 4242, `samara drive`, samara-bench 0.0.1 (git test), session 1234567890abcdef"),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("--allow-shared-url"), std::string::npos);
  // Its own announcements are not another session.
  PresenceOptions own;
  own.own_session_id = OtherSession().session_id;
  EXPECT_TRUE(CheckUrlIsFree(&bus, own).ok());
}

TEST(Session, UnannouncedRigChannelsAreRefusedAfterOneMoreHeartbeat) {
  const std::string url = Url(7753);
  bus::LcmBus bus(url);
  Publisher older_tool(url, std::chrono::milliseconds(50), [](lcm::LCM& l) {
    samara::tachometer_t m{};
    l.publish(channels::kTachometer, &m);
  });
  const auto t0 = Clock::now();
  const Status s = CheckUrlIsFree(&bus, {});
  const double waited = Seconds(t0);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("rig channels are being published there by a process that does not announce itself"),
            std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("SAMARA_TACH ("), std::string::npos) << s.message();
  // The window, then one more heartbeat (and its margin) for a name.
  EXPECT_GE(waited, kPresenceWindowS + kSessionHeartbeatS);
  EXPECT_LT(waited, kPresenceWindowS + kSessionHeartbeatS + 1.0);
}

TEST(Session, CommandersAreNotARig) {
  const std::string url = Url(7754);
  bus::LcmBus bus(url);
  Publisher commander(url, std::chrono::milliseconds(20), [](lcm::LCM& l) {
    samara::supply_command_t m{};
    l.publish(channels::kSupplyCommand, &m);
    l.publish("SOMEONE_ELSES_CHANNEL", &m);
  });
  EXPECT_TRUE(CheckUrlIsFree(&bus, {}).ok());
}

TEST(Session, StopRequestEndsTheWindowEarly) {
  bus::LcmBus bus(Url(7755));
  std::atomic<bool> stop{true};
  PresenceOptions o;
  o.stop_requested = &stop;
  const auto t0 = Clock::now();
  EXPECT_TRUE(CheckUrlIsFree(&bus, o).ok());
  EXPECT_LT(Seconds(t0), 0.2);
}

std::string QuickRig() {
  return R"([rig]
name = "quick"
[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 10.0
max_supply_voltage_V = 0.0
max_supply_current_A = 0.0
command_timeout_s = 0.5
[devices.tach]
kind = "tachometer"
uri = "sim://"
[sim]
payload = "prop"
time_scale = 0
)";
}

TEST(Session, RuntimeRefusesABusyUrlUnlessSharingIsAllowed) {
  const std::string url = Url(7756);
  bus::LcmBus bus(url);
  Publisher other(url, std::chrono::milliseconds(200), [](lcm::LCM& l) {
    samara::session_info_t m = OtherSession();
    l.publish(channels::kSession, &m);
  });
  for (bool allow : {false, true}) {
    Result<RigFile> rig = ParseRigFile(QuickRig(), "quick.toml");
    ASSERT_TRUE(rig.ok()) << rig.status().ToString();
    RuntimeOptions o;
    o.duration_s = 0.5;
    o.allow_shared_url = allow;
    auto rt = Runtime::Create(std::move(*rig), BackendRegistry::Default(), &bus, o);
    ASSERT_TRUE(rt.ok()) << rt.status().ToString();
    const Status s = (*rt)->Run(nullptr);  // claims the URL itself
    if (!allow) {
      EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
      EXPECT_NE(s.message().find("rig 'other_rig'"), std::string::npos) << s.message();
      EXPECT_EQ((*rt)->summary().published, 0u);
    } else {
      EXPECT_TRUE(s.ok()) << s.ToString();
      EXPECT_EQ((*rt)->summary().end_reason, EndReason::kDuration);
      EXPECT_GT((*rt)->summary().published, 0u);
    }
  }
}

}  // namespace
}  // namespace samara::runtime
