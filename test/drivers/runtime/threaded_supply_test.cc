#include "drivers/runtime/threaded_supply.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace samara::runtime {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;

// A supply as slow as a GPD-3303S (every call sleeps `delay`), recording
// the calls that reached it.
class SlowSupply : public drivers::BenchSupply {
 public:
  explicit SlowSupply(milliseconds delay) : BenchSupply("slow"), delay_(delay) {}
  std::vector<std::string> calls() {
    std::lock_guard<std::mutex> l(mu_);
    return calls_;
  }
  std::atomic<bool> fail_reads{false};
  std::atomic<int> stops{0};

  Result<std::string> Identify() override { return std::string("SLOW"); }
  Status SetVoltage(int ch, double v) override { return Record("V" + std::to_string(ch), v); }
  Status SetCurrentLimit(int ch, double a) override { return Record("I" + std::to_string(ch), a); }
  Status SetOutput(bool on) override {
    output_on_ = on;
    return Record(on ? "OUT1" : "OUT0", 0);
  }
  Result<drivers::SupplyChannelState> ReadChannel(int ch) override {
    std::this_thread::sleep_for(delay_);
    if (fail_reads) return UnavailableError("slow: no answer");
    drivers::SupplyChannelState s;
    s.channel = ch;
    s.output_on = output_on_;
    return s;
  }
  int channel_count() const override { return 2; }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override { return Status::Ok(); }
  Status OnStop() override {
    output_on_ = false;
    ++stops;
    return Status::Ok();
  }

 private:
  Status Record(const std::string& what, double) {
    std::this_thread::sleep_for(delay_);
    std::lock_guard<std::mutex> l(mu_);
    calls_.push_back(what);
    return Status::Ok();
  }
  milliseconds delay_;
  std::mutex mu_;
  std::vector<std::string> calls_;
  std::atomic<bool> output_on_{false};
};

void WaitIdle(const ThreadedSupply& s) {
  for (int i = 0; i < 500 && !s.idle(); ++i) std::this_thread::sleep_for(milliseconds(5));
}

TEST(ThreadedSupplyTest, SetpointsDoNotBlockAndAreAppliedInOrder) {
  auto inner = std::make_unique<SlowSupply>(milliseconds(150));
  SlowSupply* raw = inner.get();
  ThreadedSupply supply(std::move(inner));
  ASSERT_TRUE(supply.Configure().ok());
  ASSERT_TRUE(supply.Start().ok());  // waits for the first reading of both channels
  ASSERT_TRUE(supply.ReadChannel(2).ok());

  const auto t0 = steady_clock::now();
  // The runtime's order; the worker may take them in one batch or several,
  // and within a batch it applies limits before voltages before the output.
  ASSERT_TRUE(supply.SetCurrentLimit(1, 1.0).ok());
  ASSERT_TRUE(supply.SetVoltage(1, 2.5).ok());
  ASSERT_TRUE(supply.SetOutput(true).ok());
  // Three calls that take 450 ms on the instrument return at once: the
  // control loop keeps its rate (a generous bound; the point is "not 450").
  EXPECT_LT(steady_clock::now() - t0, milliseconds(100));

  WaitIdle(supply);
  std::vector<std::string> c = raw->calls();
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], "I1");  // limit before voltage before output
  EXPECT_EQ(c[1], "V1");
  EXPECT_EQ(c[2], "OUT1");
  // The next poll shows the output on.
  for (int i = 0; i < 100 && !supply.ReadChannel(1)->output_on; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_TRUE(supply.ReadChannel(1)->output_on);
}

TEST(ThreadedSupplyTest, OnlyTheLatestSetpointReachesTheWire) {
  auto inner = std::make_unique<SlowSupply>(milliseconds(100));
  SlowSupply* raw = inner.get();
  ThreadedSupply supply(std::move(inner));
  ASSERT_TRUE(supply.Configure().ok());
  ASSERT_TRUE(supply.Start().ok());
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(supply.SetVoltage(1, 0.1 * k).ok());
  WaitIdle(supply);
  EXPECT_LE(raw->calls().size(), 2u);  // at most one in flight plus the latest
}

TEST(ThreadedSupplyTest, WorkerFailureIsReturnedAndStopIsSafe) {
  auto inner = std::make_unique<SlowSupply>(milliseconds(20));
  SlowSupply* raw = inner.get();
  ThreadedSupply supply(std::move(inner));
  ASSERT_TRUE(supply.Configure().ok());
  ASSERT_TRUE(supply.Start().ok());
  raw->fail_reads = true;
  Status s;
  for (int i = 0; i < 200 && s.ok(); ++i) {
    std::this_thread::sleep_for(milliseconds(10));
    s = supply.ReadChannel(1).status();
  }
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_EQ(supply.SetVoltage(1, 1.0).code(), StatusCode::kUnavailable);
  supply.Fault(s);  // what the runtime does: the wrapped device is stopped
  EXPECT_EQ(supply.state(), drivers::LifecycleState::kFault);
  EXPECT_GE(raw->stops.load(), 1);
}

TEST(ThreadedSupplyTest, StartFailsWhenNoReadingArrives) {
  auto inner = std::make_unique<SlowSupply>(milliseconds(5));
  inner->fail_reads = true;
  ThreadedSupply supply(std::move(inner));
  ASSERT_TRUE(supply.Configure().ok());
  EXPECT_EQ(supply.Start().code(), StatusCode::kUnavailable);
  EXPECT_EQ(supply.state(), drivers::LifecycleState::kFault);
}

}  // namespace
}  // namespace samara::runtime
