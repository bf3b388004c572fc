// Standalone tachometer emulator on a pty, for manual tests:
//   samara_tach_emulator --kind ut372 --rpm 1800        ut372+serial://PTY
//   samara_tach_emulator --kind tachline --rpm 1800     tachline://PTY?unit=rpm
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "test/emulators/tachometer/tachometer_emulator.h"

int main(int argc, char** argv) {
  using namespace samara::emulators;
  CLI::App app{"UT372 or line tachometer emulator on a pseudo-terminal"};
  std::string kind = "ut372";
  double rpm = 1800.0, rate_hz = 2.0, seconds = 0.0;
  app.add_option("--kind", kind, "ut372 or tachline")->check(CLI::IsMember({"ut372", "tachline"}));
  app.add_option("--rpm", rpm, "mean speed [rpm]")->check(CLI::Range(0.0, 99998.0));
  app.add_option("--rate", rate_hz, "readings per second (the UT372 sends about 2)")
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--seconds", seconds, "stop after this long (0 = until killed)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  const bool ut372 = kind == "ut372";
  const samara::Status unused = samara::UnavailableError("unused");
  auto u = ut372 ? Ut372Emulator::OpenPty() : samara::Result<Ut372Emulator>(unused);
  auto l = ut372 ? samara::Result<LineTachEmulator>(unused) : LineTachEmulator::OpenPty();
  if (ut372 ? !u.ok() : !l.ok()) {
    std::fprintf(stderr, "samara_tach_emulator: %s\n",
                 (ut372 ? u.status() : l.status()).ToString().c_str());
    return 1;
  }
  const std::string path = ut372 ? u->slave_path() : l->slave_path();
  std::printf("pty %s — use %s://%s%s\n", path.c_str(), ut372 ? "ut372+serial" : "tachline",
              path.c_str(), ut372 ? "" : "?unit=rpm");
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; seconds == 0.0 || k < static_cast<long>(seconds * rate_hz); ++k) {
    const double value = std::round(rpm * (1.0 + 0.01 * std::sin(0.3 * k)));
    samara::Status s =
        ut372 ? u->SendReading(value) : l->SendLine(fmt::format("{:.1f}", value), true);
    if (!s.ok() && s.code() != samara::StatusCode::kDeadlineExceeded) {
      std::fprintf(stderr, "samara_tach_emulator: %s\n", s.ToString().c_str());
      return 1;
    }
    std::this_thread::sleep_until(
        start + std::chrono::microseconds(static_cast<long>((k + 1) * 1e6 / rate_hz)));
  }
  return 0;
}
