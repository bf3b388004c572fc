// Standalone ODrive emulator for trying the driver by hand:
//   odrive_emulator --firmware 0.5.6
// prints the rig-file URI of its pseudo-terminal, then serves until Ctrl-C.
#include <csignal>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "test/emulators/odrive/odrive_emulator.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ODrive v3 (ASCII protocol) emulator on a pseudo-terminal"};
  samara::emulators::OdriveEmulatorOptions opts;
  int major = 0, minor = 5, revision = 6;
  app.add_option("--fw-major", major, "firmware major version")->check(CLI::Range(0, 255));
  app.add_option("--fw-minor", minor, "firmware minor version (4 = 0.4.x, encoder counts)")
      ->check(CLI::Range(0, 255));
  app.add_option("--fw-revision", revision, "firmware revision")->check(CLI::Range(0, 255));
  app.add_option("--counts-per-rev", opts.counts_per_rev, "encoder counts per turn (0.4.x)")
      ->check(CLI::PositiveNumber);
  app.add_option("--tau", opts.velocity_time_constant_s, "velocity time constant, s")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  opts.firmware = {major, minor, revision};
  auto emu = samara::emulators::OdriveEmulator::Start(opts);
  if (!emu.ok()) {
    std::fprintf(stderr, "odrive_emulator: %s\n", emu.status().ToString().c_str());
    return 1;
  }
  std::printf("uri = \"odrive://%s\"\n", (*emu)->path().c_str());
  std::fflush(stdout);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}
