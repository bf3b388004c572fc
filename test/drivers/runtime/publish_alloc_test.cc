// The steady-state sample path — sim rig advance, F/T read into a reserved
// buffer, struct → LCM message, encode into the reused buffer — makes no
// heap allocation (a counting operator new, after Drake's limit_malloc).
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "drivers/runtime/lcm_convert.h"
#include "drivers/sim/sim_devices.h"
#include "drivers/sim/sim_rig.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace samara::runtime {
namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(PublishPath, SteadyStateDoesNotAllocate) {
  sim::SimParams p;
  p.payload = sim::Payload::kWing;
  p.wing_r_m = {0.03, 0.15, 0.30};
  p.wing_chord_m = {0.05, 0.085, 0.04};
  p.beta_rad = 0.35;
  auto rig = sim::SimRig::Create(p, 0);
  ASSERT_TRUE(rig.ok());
  toml::table settings;
  settings.insert("rate_Hz", 7000);
  auto ft = sim::CreateSimForceTorqueSensor(rig->get(), "load_cell", settings, "test");
  ASSERT_TRUE(ft.ok());
  ASSERT_TRUE((*ft)->Configure().ok() && (*ft)->Start().ok());
  (*rig)->CommandTurntable(20.0);
  std::vector<drivers::ForceTorqueSample> batch;
  batch.reserve(1024);
  samara::force_torque_t msg;
  MessageEncoder encoder;
  auto one_tick = [&](int64_t t_us) {
    (*rig)->AdvanceTo(t_us);
    batch.clear();
    if (!(*ft)->Read(std::chrono::microseconds(0), &batch).ok()) return 0;
    int bytes = 0;
    for (const auto& s : batch) {
      ToLcm(s, &msg);
      auto e = encoder.Encode(msg);
      if (e.ok()) bytes += e->second;
    }
    return bytes;
  };
  for (int k = 1; k <= 10; ++k) one_tick(k * 10'000);  // warm-up
  long allocations = 0;
  int bytes = 0;
  {
    CountAllocations count;
    for (int k = 11; k <= 1000; ++k) bytes += one_tick(k * 10'000);
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(bytes, 69000 * 60);  // ≈ 69 300 samples were converted and encoded
  // The counter works: an allocation under it is seen.
  {
    CountAllocations count;
    std::vector<int>* v = new std::vector<int>(10);
    delete v;
    EXPECT_GE(count.count(), 2);
  }
}

}  // namespace
}  // namespace samara::runtime
