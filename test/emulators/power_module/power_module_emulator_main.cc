// Standalone power-module emulator for manual tests:
//   samara_powermod_emulator                     pty; prints the path
//   samara_powermod_emulator --udp 5005          datagrams to 127.0.0.1:5005
//   … --raw --drop 0.02 --garbage 0.01 --seconds 10
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "test/emulators/power_module/power_module_emulator.h"

int main(int argc, char** argv) {
  using samara::emulators::PowerModuleEmulator;
  CLI::App app{"Power-module emulator ($PWR lines at 30 Hz) on a pty or UDP to 127.0.0.1"};
  int udp_port = 0;
  double rate_hz = 30.0, seconds = 0.0, voltage_V = 4.0, current_A = 0.8;
  bool raw = false;
  uint64_t seed = 1;
  samara::emulators::PowerFaultRates faults;
  app.add_option("--udp", udp_port, "send to 127.0.0.1:PORT instead of a pty")
      ->check(CLI::Range(1, 65535));
  app.add_option("--rate", rate_hz, "lines per second")->check(CLI::Range(0.1, 1000.0));
  app.add_option("--seconds", seconds, "stop after this long (0 = until killed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--voltage", voltage_V, "mean voltage [V]");
  app.add_option("--current", current_A, "mean current [A]");
  app.add_flag("--raw", raw, "send $PWRRAW ADS1115 codes (ACS712-05B at 2.5 V zero)");
  app.add_option("--drop", faults.drop, "probability a line is lost")->check(CLI::Range(0.0, 1.0));
  app.add_option("--reorder", faults.reorder, "probability a line is swapped with the next")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--garbage", faults.garbage, "probability of a garbage line")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--bad-checksum", faults.bad_checksum, "probability of a corrupted line")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--partial", faults.partial, "probability of a cut line")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "fault generator seed");
  CLI11_PARSE(app, argc, argv);

  auto emulator = udp_port ? PowerModuleEmulator::OpenUdp(static_cast<uint16_t>(udp_port))
                           : PowerModuleEmulator::OpenPty();
  if (!emulator.ok()) {
    std::fprintf(stderr, "samara_powermod_emulator: %s\n", emulator.status().ToString().c_str());
    return 1;
  }
  auto& e = **emulator;
  e.set_faults(faults, seed);
  e.set_period_us(static_cast<uint32_t>(1e6 / rate_hz));
  if (udp_port) {
    std::printf("sending to 127.0.0.1:%d — use powermod+udp://127.0.0.1:%d\n", udp_port,
                udp_port);
  } else {
    std::printf("pty %s — use powermod://%s\n", e.slave_path().c_str(), e.slave_path().c_str());
  }
  std::fflush(stdout);
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; seconds == 0.0 || k < static_cast<long>(seconds * rate_hz); ++k) {
    const double v = voltage_V + 0.05 * std::sin(0.5 * k / rate_hz);
    const double i = current_A + 0.1 * std::sin(2.0 * k / rate_hz);
    constexpr double kVoltsPerCode = 6.144 / 32768;  // ADS1115 at ±6.144 V
    samara::Status s = raw ? e.EmitRaw(std::lround(v / kVoltsPerCode),
                                       std::lround((2.5 + 0.185 * i) / kVoltsPerCode))
                           : e.Emit(v, i);
    // A pty nobody reads fills up; keep going as the module would.
    if (!s.ok() && s.code() != samara::StatusCode::kDeadlineExceeded) {
      std::fprintf(stderr, "samara_powermod_emulator: %s\n", s.ToString().c_str());
      return 1;
    }
    std::this_thread::sleep_until(
        start + (k + 1) * std::chrono::duration_cast<std::chrono::steady_clock::duration>(period));
  }
  (void)e.Flush();
  const auto& l = e.ledger();
  std::printf("sent: valid %llu, dropped %llu, malformed %llu, late %llu\n",
              static_cast<unsigned long long>(l.valid), static_cast<unsigned long long>(l.dropped),
              static_cast<unsigned long long>(l.malformed),
              static_cast<unsigned long long>(l.late));
  return 0;
}
