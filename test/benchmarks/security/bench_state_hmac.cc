// The cost of signing state messages: HMAC-SHA256 (libsodium's
// crypto_auth_hmacsha256) over each message as the runtime encodes it, per
// type, beside the cost of encoding it; and the CPU one core spends signing
// 10k messages a second, paced as a rig publishes them (the worst bench:
// a 7 kHz Net F/T with gauges, turntable, supply, power and tachometer).
//   build/test/benchmarks/security/bench_state_hmac
#include <sodium.h>
#include <time.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "samara/force_torque_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace {

samara::force_torque_t Ft() {
  samara::force_torque_t m{};
  m.utime = m.receive_utime = 1'700'000'000'000'000;
  m.sequence = 12345;
  m.force[2] = 1.5;
  m.num_gauges = 6;  // the DAQ path: the largest state message
  m.gauge_volts.assign(6, 0.25);
  return m;
}
samara::turntable_state_t Tt() {
  samara::turntable_state_t m{};
  m.utime = m.receive_utime = 1'700'000'000'000'000;
  m.rate_rad_per_s = 20.0;
  return m;
}
samara::supply_state_t Supply() {
  samara::supply_state_t m{};
  m.utime = 1'700'000'000'000'000;
  return m;
}

template <typename Msg>
std::vector<uint8_t> Encoded(const Msg& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

struct Key {
  unsigned char bytes[crypto_auth_hmacsha256_KEYBYTES];
  Key() { crypto_auth_hmacsha256_keygen(bytes); }
};

template <typename Msg>
void BM_Encode(benchmark::State& state, Msg m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  for (auto _ : state) {
    ++m.utime;
    benchmark::DoNotOptimize(m.encode(b.data(), 0, static_cast<int>(b.size())));
  }
  state.counters["bytes"] = static_cast<double>(b.size());
}

template <typename Msg>
void BM_Hmac(benchmark::State& state, Msg m) {
  const Key key;
  std::vector<uint8_t> b = Encoded(m);
  unsigned char mac[crypto_auth_hmacsha256_BYTES];
  for (auto _ : state) {
    ++b[8];  // a new message each time (its utime)
    crypto_auth_hmacsha256(mac, b.data(), b.size(), key.bytes);
    benchmark::DoNotOptimize(mac);
  }
  state.counters["bytes"] = static_cast<double>(b.size());
}

// Encode + sign, as a signing publisher would: the whole added cost is the
// HMAC, this is the total per message.
template <typename Msg>
void BM_EncodeAndHmac(benchmark::State& state, Msg m) {
  const Key key;
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  unsigned char mac[crypto_auth_hmacsha256_BYTES];
  for (auto _ : state) {
    ++m.utime;
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    crypto_auth_hmacsha256(mac, b.data(), b.size(), key.bytes);
    benchmark::DoNotOptimize(mac);
  }
}

double ThreadCpuS() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

// 10k messages a second for 2 s, in 1 ms batches (10 messages, the largest
// type), paced on the wall clock: the CPU of this thread over the wall time
// is the share of one core that signing takes at that rate.
void BM_SignAt10kPerSecond(benchmark::State& state) {
  const Key key;
  std::vector<uint8_t> b = Encoded(Ft());
  unsigned char mac[crypto_auth_hmacsha256_BYTES];
  constexpr int kPerMs = 10;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = ThreadCpuS();
    uint64_t signed_n = 0;
    for (int ms = 0; ms < 2000; ++ms) {
      for (int k = 0; k < kPerMs; ++k) {
        ++b[8];
        crypto_auth_hmacsha256(mac, b.data(), b.size(), key.bytes);
        benchmark::DoNotOptimize(mac);
        ++signed_n;
      }
      std::this_thread::sleep_until(t0 + std::chrono::milliseconds(ms + 1));
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = ThreadCpuS() - cpu0;
    state.SetIterationTime(wall);
    state.counters["msgs_per_s"] = signed_n / wall;
    state.counters["cpu_percent_of_one_core"] = 100.0 * cpu / wall;
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_Encode, force_torque_6_gauges, Ft());
BENCHMARK_CAPTURE(BM_Hmac, force_torque_6_gauges, Ft());
BENCHMARK_CAPTURE(BM_EncodeAndHmac, force_torque_6_gauges, Ft());
BENCHMARK_CAPTURE(BM_Encode, turntable_state, Tt());
BENCHMARK_CAPTURE(BM_Hmac, turntable_state, Tt());
BENCHMARK_CAPTURE(BM_Hmac, supply_state, Supply());
BENCHMARK(BM_SignAt10kPerSecond)->UseManualTime()->Iterations(3)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  if (sodium_init() < 0) {
    std::fprintf(stderr, "libsodium cannot be initialised\n");
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
