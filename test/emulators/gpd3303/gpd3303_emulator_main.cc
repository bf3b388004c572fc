// Standalone GPD-3303S emulator for trying the driver by hand:
//   gpd3303_emulator --terminator cr --status-bit-order manual
// prints the rig-file URI of its pseudo-terminal, then serves until Ctrl-C.
#include <csignal>
#include <cstdio>
#include <map>
#include <thread>

#include <CLI/CLI.hpp>

#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  using samara::drivers::gpd3303::ReplyTerminator;
  using samara::drivers::gpd3303::StatusBitOrder;
  CLI::App app{"GW Instek GPD-3303S emulator on a pseudo-terminal"};
  samara::emulators::Gpd3303EmulatorOptions opts;
  const std::map<std::string, ReplyTerminator> terminators{{"cr", ReplyTerminator::kCr},
                                                           {"crlf", ReplyTerminator::kCrLf}};
  const std::map<std::string, StatusBitOrder> orders{{"manual", StatusBitOrder::kManual},
                                                     {"reversed", StatusBitOrder::kReversed}};
  app.add_option("--terminator", opts.terminator, "reply terminator: cr | crlf")
      ->transform(CLI::CheckedTransformer(terminators));
  app.add_option("--status-bit-order", opts.status_bit_order, "manual | reversed")
      ->transform(CLI::CheckedTransformer(orders));
  app.add_option("--baud", opts.baud, "baud reported in STATUS?")->check(CLI::IsMember({9600, 57600, 115200}));
  app.add_option("--time-scale", opts.time_scale, "scales the response times")
      ->check(CLI::Range(0.001, 1.0));
  app.add_flag("!--no-unit-suffix", opts.unit_suffix, "readings without a V/A suffix");
  bool ignore_output_off = false;
  app.add_flag("--ignore-output-off", ignore_output_off, "take OUT0 and ignore it (a stuck output relay)");
  CLI11_PARSE(app, argc, argv);
  auto emu = samara::emulators::Gpd3303Emulator::Start(opts);
  if (!emu.ok()) {
    std::fprintf(stderr, "gpd3303_emulator: %s\n", emu.status().ToString().c_str());
    return 1;
  }
  if (ignore_output_off) (*emu)->InjectFault(samara::emulators::Gpd3303Fault::kIgnoresOutputOff);
  std::printf("uri = \"gpd3303://%s\"\nbaud = %d\nstatus_bit_order = \"%s\"\n", (*emu)->path().c_str(),
              opts.baud, samara::drivers::gpd3303::StatusBitOrderName(opts.status_bit_order));
  std::fflush(stdout);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}
