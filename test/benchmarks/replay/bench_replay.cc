// Replay speed (issue 6, "Performance"): reading and reducing a recorded
// log against reading the same bytes raw from the page cache.
//
//   bench_replay [LOG] [--benchmark_...]
//
// Without LOG it writes the demo's log in /tmp: a sim_wing.toml run as
// `samara log` records it (141 s, load cell at 1 kHz, turntable at 50 Hz,
// supply at 5 Hz on two channels, device status, markers and session
// announcements; ≈ 17 MB, 150 k events). The figures that matter are the
// bytes_per_second of BM_ReadRecordedLog and BM_ReduceLog against BM_RawRead
// (the issue asks for ≥ 25 %).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/logio/event_log.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"
#include "lib/replay/reduction_report.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace {

std::string g_log;

template <typename Msg>
void Put(samara::logio::EventLogWriter* w, const char* channel, int64_t t, const Msg& m,
         std::vector<uint8_t>* buf) {
  buf->resize(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf->data(), 0, static_cast<int>(buf->size()));
  (void)w->Write(channel, t, buf->data(), buf->size());
}

// The schedule of datasets/rigs/sim_wing.toml: rest 5 s, five speeds
// 2π–14π rad/s (settle 5 s, measure 20 s), spin-down 6.4 s, rest 5 s.
void WriteDemoLog(const std::string& path) {
  auto w = samara::logio::EventLogWriter::Create(path, true);
  if (!w.ok()) {
    std::fprintf(stderr, "bench_replay: %s\n", w.status().message().c_str());
    std::exit(1);
  }
  const int64_t t0 = 1'797'579'860'000'000;
  struct P {
    int8_t phase;
    int step;
    double rate, duration;
  };
  std::vector<P> phases = {{0, -1, 0, 5}};
  for (int k = 0; k < 5; ++k) {
    phases.push_back({1, k, 2 * M_PI * (1 + 1.5 * k), 5});
    phases.push_back({2, k, 2 * M_PI * (1 + 1.5 * k), 20});
  }
  phases.push_back({1, 5, 0, 6.4});
  phases.push_back({0, 5, 0, 5});
  phases.push_back({3, 5, 0, 0});
  samara::session_info_t session;
  session.utime = t0;
  session.session_id = 0x5a5a;
  session.software_version = "bench";
  session.hostname = "bench";
  session.pid = 1;
  session.command = "drive";
  session.rig_name = "sim_wing";
  session.rig_file_name = "sim_wing.toml";
  session.rig_file_toml =
      "[rig]\nname = \"sim_wing\"\n[devices.load_cell]\nkind = \"force_torque\"\nuri = "
      "\"sim://\"\nrate_Hz = 1000\n"
      "[devices.turntable]\nkind = \"turntable\"\nuri = \"sim://\"\npublish_rate_Hz = "
      "50\n[sim]\npayload = \"wing\"\n";
  session.plan_file_name = session.plan_toml = "";
  std::vector<uint8_t> buf;
  double start = 0.0;
  int64_t ft_seq = 0;
  for (const P& p : phases) {
    const int64_t ts = t0 + static_cast<int64_t>(std::llround(start * 1e6));
    samara::run_marker_t m;
    m.utime = m.receive_utime = ts;
    m.step = p.step;
    m.kind = "wing";
    m.config = "w3_b20";
    m.wing = "w3";
    m.beta_deg = 20;
    m.setpoint_rate_rad_per_s = p.rate;
    m.setpoint_voltage_V = NAN;
    m.phase = p.phase;
    m.session_id = session.session_id;
    m.planned_duration_s = p.duration;
    m.planned_steps = 5;
    session.utime = ts;
    Put(w->get(), samara::channels::kSession, ts, session, &buf);
    Put(w->get(), samara::channels::kRunMarker, ts, m, &buf);
    for (int64_t us = 0; us < static_cast<int64_t>(p.duration * 1e6); us += 1000) {
      const int64_t t = ts + us;
      const double rate = p.phase == 1 || p.phase == 2 ? p.rate : 0.0;
      samara::force_torque_t ft{};
      ft.utime = t;
      ft.receive_utime = t + 200;
      ft.sequence = static_cast<int32_t>(ft_seq++);
      ft.force[2] = 5e-4 * rate * rate;
      ft.torque[0] = 5e-4 * rate * rate * 0.15;
      ft.torque[2] = 3.7e-5 * rate * rate;
      ft.num_gauges = 0;
      Put(w->get(), samara::channels::kForceTorque, t + 200, ft, &buf);
      if (us % 20000 == 0) {
        samara::turntable_state_t tt{};
        tt.utime = t;
        tt.receive_utime = t + 300;
        tt.rate_rad_per_s = tt.commanded_rate_rad_per_s = rate;
        Put(w->get(), samara::channels::kTurntableState, t + 300, tt, &buf);
      }
      if (us % 200000 == 0) {
        for (int8_t ch : {1, 2}) {
          samara::supply_state_t s{};
          s.utime = t;
          s.receive_utime = t + 400;
          s.channel = ch;
          Put(w->get(), samara::channels::kSupplyState, t + 400, s, &buf);
        }
      }
      if (us % 1000000 == 0) {
        for (const char* dev : {"load_cell", "turntable", "supply"}) {
          samara::device_status_t d;
          d.utime = t;
          d.device = dev;
          d.backend_uri = "sim://";
          d.lifecycle_state = 2;
          d.samples = ft_seq;
          d.dropped = d.malformed = d.timeouts = 0;
          d.last_fault = "";
          Put(w->get(), samara::channels::kDeviceStatus, t + 500, d, &buf);
        }
        session.utime = t;
        Put(w->get(), samara::channels::kSession, t, session, &buf);
      }
    }
    start += p.duration;
  }
  (void)(*w)->Close();
}

size_t FileBytes() { return static_cast<size_t>(std::filesystem::file_size(g_log)); }

// `cat FILE > /dev/null`: read(2) into one buffer, from the page cache.
void BM_RawRead(benchmark::State& state) {
  std::vector<char> buf(1 << 20);
  for (auto _ : state) {
    int fd = ::open(g_log.c_str(), O_RDONLY);
    size_t total = 0;
    for (ssize_t k; (k = ::read(fd, buf.data(), buf.size())) > 0;) total += static_cast<size_t>(k);
    ::close(fd);
    benchmark::DoNotOptimize(total);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

// The event framing alone (lib/logio, zero-copy views).
void BM_EventFraming(benchmark::State& state) {
  for (auto _ : state) {
    auto r = samara::logio::EventLogReader::Open(g_log);
    samara::logio::LogEventView e;
    size_t n = 0;
    while (*(*r)->Next(&e)) n += e.size;
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

// The same through the copying API the exporter uses.
void BM_EventFramingCopy(benchmark::State& state) {
  for (auto _ : state) {
    auto r = samara::logio::EventLogReader::Open(g_log);
    samara::logio::LogEvent e;
    size_t n = 0;
    while (*(*r)->Next(&e)) n += e.data.size();
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

// Log → the plain series of each run (what replay reads).
void BM_ReadRecordedLog(benchmark::State& state) {
  for (auto _ : state) {
    auto log = samara::replay::ReadRecordedLog(g_log);
    if (!log.ok()) state.SkipWithError(log.status().message().c_str());
    benchmark::DoNotOptimize(log);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

// Everything `samara reduce` does but start the process and write files.
void BM_ReduceLog(benchmark::State& state) {
  for (auto _ : state) {
    auto log = samara::replay::ReadRecordedLog(g_log);
    if (!log.ok()) {
      state.SkipWithError(log.status().message().c_str());
      break;
    }
    auto red = samara::replay::ReduceRecordedLog(*log);
    if (!red.ok()) {
      state.SkipWithError(red.status().message().c_str());
      break;
    }
    auto csv = samara::replay::PointsCsv(*log, *red, red->kind);
    benchmark::DoNotOptimize(csv);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

// The reduction alone, on a log read once.
void BM_ReduceOnly(benchmark::State& state) {
  auto log = samara::replay::ReadRecordedLog(g_log);
  if (!log.ok()) {
    state.SkipWithError(log.status().message().c_str());
    return;
  }
  for (auto _ : state) {
    auto red = samara::replay::ReduceRecordedLog(*log);
    benchmark::DoNotOptimize(red);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * FileBytes()));
}

BENCHMARK(BM_RawRead)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_EventFraming)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_EventFramingCopy)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ReadRecordedLog)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ReduceOnly)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_ReduceLog)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc > 1 && argv[1][0] != '-') {
    g_log = argv[1];
  } else {
    g_log = (std::filesystem::temp_directory_path() / "samara_bench_replay_demo.lcm").string();
    WriteDemoLog(g_log);
  }
  std::printf("log: %s (%.1f MB)\n", g_log.c_str(), FileBytes() / 1e6);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
