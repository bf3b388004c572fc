// Standalone Net F/T emulator for trying the driver by hand:
//   netft_emulator --cpf 1000000 --cpt 1000 --force-units 2 --torque-units 4
// prints the rig-file URI and settings, then serves until Ctrl-C.
#include <csignal>
#include <cstdio>
#include <thread>

#include <CLI/CLI.hpp>

#include "test/emulators/netft/netft_emulator.h"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ATI Net F/T emulator on 127.0.0.1 (RDT, READCALINFO, netftapi2.xml)"};
  samara::emulators::NetFtEmulatorOptions opts;
  uint32_t cpf = 1000000, cpt = 1000000;
  int fu = 2, tu = 3;
  app.add_option("--cpf", cpf, "counts per force unit")->check(CLI::PositiveNumber);
  app.add_option("--cpt", cpt, "counts per torque unit")->check(CLI::PositiveNumber);
  app.add_option("--force-units", fu, "1 lbf 2 N 3 klbf 4 kN 5 kg 6 g")->check(CLI::Range(1, 6));
  app.add_option("--torque-units", tu, "1 lbf-in 2 lbf-ft 3 N-m 4 N-mm 5 kg-cm 6 kN-m")
      ->check(CLI::Range(1, 6));
  app.add_option("--rate", opts.rate_hz, "RDT rate, Hz")->check(CLI::Range(1, 7000));
  CLI11_PARSE(app, argc, argv);
  opts.calinfo.counts_per_force = cpf;
  opts.calinfo.counts_per_torque = cpt;
  opts.calinfo.force_units = static_cast<uint8_t>(fu);
  opts.calinfo.torque_units = static_cast<uint8_t>(tu);
  auto emu = samara::emulators::NetFtEmulator::Start(opts);
  if (!emu.ok()) {
    std::fprintf(stderr, "netft_emulator: %s\n", emu.status().ToString().c_str());
    return 1;
  }
  std::printf("uri = \"%s\"\ntcp_port = %u\nhttp_port = %u\n", (*emu)->rdt_uri().c_str(),
              (*emu)->tcp_port(), (*emu)->http_port());
  std::fflush(stdout);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return 0;
}
