// The driving process of gpd3303_deadman_test: it configures a GPD-3303S
// (the test's emulator), and then ends as the mode says, so the test can see
// what the dead-man supervisor does about it:
//   on        start, 2.0 V on channel 1, output on; then wait to be killed
//   throw     as `on`, then an uncaught exception in a worker thread
//   stop      as `on`, then the driver's own stop; "stopped", and exit 0
//             once a line arrives on stdin
//   configure configure only (as `samara doctor`); then wait to be killed
// Each prints "ready <supervisor pid>" on stdout when it is set.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>

#include "drivers/gpd3303/gpd3303_supply.h"

namespace {

int Fail(const samara::Status& s) {
  std::fprintf(stderr, "deadman_driver: %s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using samara::drivers::gpd3303::CreateGpd3303Supply;
  using samara::drivers::gpd3303::Gpd3303Supply;
  if (argc < 3) {
    std::fprintf(stderr, "usage: deadman_driver PTY MODE [deadman_timeout_s]\n");
    return 2;
  }
  const std::string mode = argv[2];
  toml::table settings{{"reply_timeout_s", 0.5}};
  if (argc > 3) settings.insert("deadman_timeout_s", std::stod(argv[3]));
  auto made = CreateGpd3303Supply(std::string("gpd3303://") + argv[1], settings);
  if (!made.ok()) return Fail(made.status());
  auto& supply = static_cast<Gpd3303Supply&>(**made);
  if (samara::Status s = supply.Configure(); !s.ok()) return Fail(s);
  if (mode != "configure") {
    if (samara::Status s = supply.Start(); !s.ok()) return Fail(s);
    if (samara::Status s = supply.SetCurrentLimit(1, 1.0); !s.ok()) return Fail(s);
    if (samara::Status s = supply.SetVoltage(1, 2.0); !s.ok()) return Fail(s);
    if (samara::Status s = supply.SetOutput(true); !s.ok()) return Fail(s);
  }
  if (mode == "stop") {
    if (samara::Status s = supply.Stop(); !s.ok()) return Fail(s);
    std::printf("stopped %d\n", static_cast<int>(supply.deadman_pid()));
    std::fflush(stdout);
    std::string line;
    std::getline(std::cin, line);
    return 0;
  }
  std::printf("ready %d\n", static_cast<int>(supply.deadman_pid()));
  std::fflush(stdout);
  if (mode == "throw") {
    std::thread([] { throw std::runtime_error("a worker thread's uncaught exception"); }).join();
  }
  // Keep the line busy as a control loop would, until killed.
  for (;;) {
    (void)supply.ReadChannel(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}
