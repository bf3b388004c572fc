#include "lib/bus/lcm_bus.h"

#include <cstdlib>
#include <stdexcept>

#include <gtest/gtest.h>

#include "samara/tachometer_t.hpp"

namespace samara::bus {
namespace {

TEST(LcmBusTest, PublishesAndSubscribesInProcess) {
  LcmBus bus("memq://");
  ASSERT_TRUE(bus.ok());
  std::vector<double> got;
  ASSERT_TRUE(bus.Subscribe<samara::tachometer_t>(
                     "TACH.*", [&](const std::string& ch, const samara::tachometer_t& m) {
                       EXPECT_EQ(ch, "TACH_A");
                       got.push_back(m.omega_rad_per_s);
                     })
                  .ok());
  for (int i = 0; i < 3; ++i) {
    samara::tachometer_t m{i, i, 1.5 * i};
    ASSERT_TRUE(bus.Publish("TACH_A", m).ok());
    ASSERT_TRUE(bus.Publish("OTHER", m).ok());
  }
  for (int i = 0; i < 10; ++i) (void)bus.HandleFor(0);
  EXPECT_EQ(got, (std::vector<double>{0.0, 1.5, 3.0}));
}

TEST(LcmBusTest, HandlerExceptionsAreCountedNotPropagated) {
  LcmBus bus("memq://");
  ASSERT_TRUE(bus.Subscribe<samara::tachometer_t>(
                     "T", [](const std::string&, const samara::tachometer_t&) {
                       throw std::runtime_error("bad");
                     })
                  .ok());
  samara::tachometer_t m{};
  ASSERT_TRUE(bus.Publish("T", m).ok());
  auto n = bus.HandleFor(100);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(bus.handler_errors(), 1u);
}

TEST(LcmBusTest, BadUrlIsUnavailable) {
  LcmBus bus("nosuchprovider://");
  EXPECT_FALSE(bus.ok());
  EXPECT_EQ(bus.status().code(), StatusCode::kUnavailable);
  samara::tachometer_t m{};
  EXPECT_FALSE(bus.Publish("T", m).ok());
  EXPECT_FALSE(bus.HandleFor(0).ok());
}

TEST(LcmBusTest, DefaultUrlHonoursTheEnvironment) {
  ::unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(DefaultLcmUrl(), "udpm://239.255.76.67:7667?ttl=0");
  ::setenv("LCM_DEFAULT_URL", "memq://", 1);
  EXPECT_EQ(DefaultLcmUrl(), "memq://");
  ::unsetenv("LCM_DEFAULT_URL");
}

}  // namespace
}  // namespace samara::bus
