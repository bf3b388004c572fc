#include "drivers/common/device_uri.h"

#include <gtest/gtest.h>

namespace samara::drivers {
namespace {

TEST(DeviceUriTest, SplitsSchemePathAndQueryInOrder) {
  auto u = ParseDeviceUri("tachline:///dev/ttyUSB1?unit=rpm&baud=9600");
  ASSERT_TRUE(u.ok()) << u.status().ToString();
  EXPECT_EQ(u->scheme, "tachline");
  EXPECT_EQ(u->path, "/dev/ttyUSB1");
  ASSERT_EQ(u->query.size(), 2u);
  EXPECT_EQ(u->query[0].first, "unit");
  EXPECT_EQ(*u->Query("baud"), "9600");
  EXPECT_EQ(u->Query("parity"), nullptr);
  EXPECT_TRUE(u->RequireDevicePath().ok());

  auto host = ParseDeviceUri("netft://192.0.2.10:49152");
  ASSERT_TRUE(host.ok());
  EXPECT_EQ(host->path, "192.0.2.10:49152");
  EXPECT_FALSE(host->RequireDevicePath().ok());
  auto sim = ParseDeviceUri("atidaq+sim://");
  ASSERT_TRUE(sim.ok());
  EXPECT_EQ(sim->scheme, "atidaq+sim");
  EXPECT_TRUE(sim->path.empty());
}

TEST(DeviceUriTest, RejectsWhatIsNoUri) {
  for (const char* bad : {"/dev/ttyUSB0", "://x", "odrive:///dev/ttyACM0?baud",
                          "odrive:///dev/ttyACM0?=1", "odrive:///dev/ttyACM0?axis=0&axis=1"}) {
    auto u = ParseDeviceUri(bad);
    EXPECT_FALSE(u.ok()) << bad;
    EXPECT_EQ(u.status().code(), StatusCode::kInvalidArgument) << bad;
  }
  EXPECT_NE(ParseDeviceUri("odrive:///dev/ttyACM0?axis=0&axis=1").status().message().find("twice"),
            std::string::npos);
  auto relative = ParseDeviceUri("odrive://ttyACM0");
  ASSERT_TRUE(relative.ok());
  Status s = relative->RequireDevicePath("/dev/ttyACM0");
  EXPECT_NE(s.message().find("expected odrive:///dev/ttyACM0"), std::string::npos) << s.message();
}

TEST(DeviceUriTest, SecondsRoundToMicroseconds) {
  EXPECT_EQ(Seconds(0.1).count(), 100000);
  EXPECT_EQ(Seconds(1.5e-6).count(), 2);
}

}  // namespace
}  // namespace samara::drivers
