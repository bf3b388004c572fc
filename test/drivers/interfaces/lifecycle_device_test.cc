#include "drivers/interfaces/devices.h"

#include <gtest/gtest.h>

namespace samara::drivers {
namespace {

// A backend whose hooks can be told to fail, counting the safe-stop calls.
class FakeDevice : public LifecycleDevice {
 public:
  FakeDevice() : LifecycleDevice("fake") {}
  Status configure_result, start_result;
  int stops = 0;

 protected:
  Status OnConfigure() override { return configure_result; }
  Status OnStart() override { return start_result; }
  Status OnStop() override {
    ++stops;
    return Status::Ok();
  }
};

TEST(LifecycleDeviceTest, NormalSequence) {
  FakeDevice d;
  EXPECT_EQ(d.state(), LifecycleState::kUnconfigured);
  ASSERT_TRUE(d.Configure().ok());
  ASSERT_TRUE(d.Start().ok());
  EXPECT_EQ(d.state(), LifecycleState::kActive);
  ASSERT_TRUE(d.Stop().ok());
  EXPECT_EQ(d.state(), LifecycleState::kConfigured);
  EXPECT_EQ(d.stops, 1);
}

TEST(LifecycleDeviceTest, StartBeforeConfigureIsRejected) {
  FakeDevice d;
  Status s = d.Start();
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(d.state(), LifecycleState::kUnconfigured);
}

TEST(LifecycleDeviceTest, FailingHookFaultsAndStopsSafely) {
  FakeDevice d;
  d.start_result = UnavailableError("no answer");
  ASSERT_TRUE(d.Configure().ok());
  EXPECT_EQ(d.Start().code(), StatusCode::kUnavailable);
  EXPECT_EQ(d.state(), LifecycleState::kFault);
  EXPECT_EQ(d.last_fault().code(), StatusCode::kUnavailable);
  EXPECT_EQ(d.stops, 1);  // the fault ran the safe stop
  EXPECT_EQ(d.Configure().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(d.Reset().ok());
  EXPECT_EQ(d.state(), LifecycleState::kUnconfigured);
}

TEST(LifecycleDeviceTest, StopIsAlwaysAllowed) {
  FakeDevice d;
  EXPECT_TRUE(d.Stop().ok());
  EXPECT_EQ(d.stops, 1);
  EXPECT_EQ(d.state(), LifecycleState::kUnconfigured);
}

}  // namespace
}  // namespace samara::drivers
