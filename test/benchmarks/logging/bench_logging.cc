// Logger throughput on host-only multicast (ttl=0), with real samara types:
//  sustained: the worst real bench traffic (force_torque_t 7000 Hz,
//    turntable_state_t 1000 Hz, power_t 1000 Hz) into `samara log` for
//    --duration-s; prints loss and the logger's CPU use (getrusage).
//  ramp: the same 7:1:1 mix at rising total rates into `samara log` and
//    `lcm-logger` side by side; prints each one's loss per step and the
//    highest loss-free rate.
// Every count comes from the files the loggers wrote, against what was
// published.
#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <functional>
#include <cstdio>
#include <map>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "lib/logio/event_log.h"
#include "samara/force_torque_t.hpp"
#include "samara/power_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"

namespace {

namespace fs = std::filesystem;
using samara::logio::testing::Child;
using samara::logio::testing::ReadText;

struct Published {
  uint64_t ft = 0, ts = 0, power = 0;
  double seconds = 0;
  uint64_t total() const { return ft + ts + power; }
};

// Publishes the 7:1:1 mix at `total_hz` for `seconds`, paced per 1 ms tick
// on absolute deadlines (a late tick catches up, so the mean rate holds).
Published Publish(samara::bus::LcmBus& bus, double total_hz, double seconds) {
  Published p;
  samara::force_torque_t ft{};
  ft.num_gauges = 6;
  ft.gauge_volts.assign(6, 0.25);
  samara::turntable_state_t ts{};
  samara::power_t pw{};
  const double ft_hz = total_hz * 7 / 9, other_hz = total_hz / 9;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto start = std::chrono::steady_clock::now();
  const int64_t ticks = static_cast<int64_t>(seconds * 1000);
  for (int64_t tick = 1; tick <= ticks; ++tick) {
    const uint64_t ft_due = static_cast<uint64_t>(ft_hz * tick / 1000);
    const uint64_t other_due = static_cast<uint64_t>(other_hz * tick / 1000);
    const int64_t now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch()).count();
    while (p.ft < ft_due) {
      ft.utime = ft.receive_utime = now_us;
      ft.sequence = static_cast<int32_t>(p.ft++);
      (void)bus.Publish(samara::channels::kForceTorque, ft);
    }
    while (p.ts < other_due) {
      ts.utime = now_us;
      ++p.ts;
      (void)bus.Publish(samara::channels::kTurntableState, ts);
      pw.utime = now_us;
      pw.sequence = static_cast<int32_t>(p.power++);
      (void)bus.Publish(samara::channels::kPower, pw);
    }
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return p;
}

std::map<std::string, uint64_t> Count(const fs::path& log) {
  std::map<std::string, uint64_t> n;
  auto r = samara::logio::EventLogReader::Open(log.string());
  if (!r.ok()) return n;
  samara::logio::LogEvent e;
  while (true) {
    auto more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    ++n[e.channel];
  }
  return n;
}

uint64_t Recorded(const std::map<std::string, uint64_t>& n) {
  uint64_t sum = 0;
  for (const char* c : {samara::channels::kForceTorque, samara::channels::kTurntableState,
                        samara::channels::kPower}) {
    if (auto it = n.find(c); it != n.end()) sum += it->second;
  }
  return sum;
}

double CpuSecondsOfChildren() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_utime.tv_sec + u.ru_utime.tv_usec * 1e-6 + u.ru_stime.tv_sec + u.ru_stime.tv_usec * 1e-6;
}

bool WaitFor(const std::function<bool()>& ready, double seconds) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

struct Loggers {
  std::unique_ptr<Child> samara, lcm_logger;
};

Loggers StartLoggers(const std::string& samara_cli, const std::string& url, const fs::path& dir,
                     bool with_lcm_logger, samara::bus::LcmBus& bus) {
  Loggers l;
  const fs::path err = dir / "samara.err";
  l.samara = std::make_unique<Child>(
      std::vector<std::string>{samara_cli, "log", "--force", "--out", (dir / "samara.log").string(),
                               "--url", url, "--status-s", "0"},
      (dir / "samara.out").string(), err.string());
  if (!WaitFor([&] { return ReadText(err).find("recording") != std::string::npos; }, 10)) {
    std::fprintf(stderr, "samara log did not start: %s\n", ReadText(err).c_str());
    std::exit(1);
  }
  if (with_lcm_logger) {
    const fs::path log = dir / "lcm-logger.log";
    fs::remove(log);
    l.lcm_logger = std::make_unique<Child>(
        std::vector<std::string>{LCM_LOGGER_PATH, "-q", "-f", "--lcm-url=" + url, log.string()});
    const uint8_t probe = 0;
    if (!WaitFor([&] {
          lcm_publish(bus.raw().getUnderlyingLCM(), "BENCH_PROBE", &probe, 1);
          std::error_code ec;
          return fs::exists(log, ec) && fs::file_size(log, ec) > 0;
        }, 10)) {
      std::fprintf(stderr, "lcm-logger did not start\n");
      std::exit(1);
    }
  }
  return l;
}

// Stops both; returns each one's CPU seconds (children are reaped one at a
// time so RUSAGE_CHILDREN tells them apart).
std::pair<double, double> StopLoggers(Loggers& l) {
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // let queues drain
  for (Child* c : {l.samara.get(), l.lcm_logger.get()}) {
    if (c != nullptr) c->Signal(SIGINT);
  }
  double t0 = CpuSecondsOfChildren();
  l.samara->Wait();
  double t1 = CpuSecondsOfChildren();
  if (l.lcm_logger != nullptr) l.lcm_logger->Wait();
  double t2 = CpuSecondsOfChildren();
  return {t1 - t0, t2 - t1};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"samara log throughput on loopback multicast"};
  std::string mode = "all";
  double duration_s = 60, step_s = 5;
  std::string samara_cli = SAMARA_CLI_PATH;
  int port = 7680;
  std::vector<double> rates = {9000, 18000, 27000, 36000, 45000, 54000, 72000, 90000};
  app.add_option("--mode", mode, "sustained | ramp | all")->capture_default_str();
  app.add_option("--duration-s", duration_s, "sustained run length [s]")->capture_default_str();
  app.add_option("--step-s", step_s, "length of each ramp step [s]")->capture_default_str();
  app.add_option("--rates", rates, "ramp total rates [msg/s]");
  app.add_option("--samara", samara_cli, "samara binary")->capture_default_str();
  app.add_option("--port", port, "multicast port (host-only, ttl=0)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const std::string url = fmt::format("udpm://239.255.76.67:{}?ttl=0", port);
  const fs::path dir = samara::logio::testing::MakeTempDir("bench-logging");
  samara::bus::LcmBus bus(url);
  if (!bus.ok()) {
    std::fprintf(stderr, "%s\n", bus.status().ToString().c_str());
    return 1;
  }
  int failures = 0;

  if (mode == "sustained" || mode == "all") {
    const auto t0 = std::chrono::steady_clock::now();
    Loggers l = StartLoggers(samara_cli, url, dir, false, bus);
    Published p = Publish(bus, 9000, duration_s);
    const double cpu = StopLoggers(l).first;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto n = Count(dir / "samara.log");
    const uint64_t got = Recorded(n);
    std::printf("sustained: %.1f s, published %llu (FT %llu, turntable %llu, power %llu) = %.0f msg/s\n",
                p.seconds, (unsigned long long)p.total(), (unsigned long long)p.ft,
                (unsigned long long)p.ts, (unsigned long long)p.power, p.total() / p.seconds);
    std::printf("sustained: samara log recorded %llu, lost %lld; CPU %.2f s over %.1f s wall = %.1f %% of one core\n",
                (unsigned long long)got, (long long)(p.total() - got), cpu, wall, 100 * cpu / wall);
    std::printf("%s", ReadText(dir / "samara.out").c_str());
    if (got != p.total()) ++failures;
  }

  if (mode == "ramp" || mode == "all") {
    std::printf("\nramp (%.0f s per step; both loggers on the same traffic):\n", step_s);
    std::printf("%10s %12s %14s %14s %16s %16s\n", "rate", "published", "samara_lost", "lcm_lost",
                "samara_cpu_%", "lcm-logger_cpu_%");
    double best_samara = 0, best_lcm = 0;
    bool samara_clean = true, lcm_clean = true;
    for (double rate : rates) {
      const auto t0 = std::chrono::steady_clock::now();
      Loggers l = StartLoggers(samara_cli, url, dir, true, bus);
      Published p = Publish(bus, rate, step_s);
      auto [cpu_samara, cpu_lcm] = StopLoggers(l);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const uint64_t s = Recorded(Count(dir / "samara.log"));
      const uint64_t c = Recorded(Count(dir / "lcm-logger.log"));
      const double achieved = p.total() / p.seconds;
      std::printf("%10.0f %12llu %14lld %14lld %16.1f %16.1f\n", achieved, (unsigned long long)p.total(),
                  (long long)(p.total() - s), (long long)(p.total() - c), 100 * cpu_samara / wall,
                  100 * cpu_lcm / wall);
      if (s != p.total()) std::printf("%s", ReadText(dir / "samara.out").c_str());
      std::fflush(stdout);
      if (s == p.total() && samara_clean) best_samara = achieved; else samara_clean = false;
      if (c == p.total() && lcm_clean) best_lcm = achieved; else lcm_clean = false;
      if (rate <= 27000 && s != p.total()) ++failures;
    }
    std::printf("(rate = achieved publish rate; the publisher shares the 2 cores with both loggers)\n");
    std::printf("max loss-free rate: samara log %.0f msg/s, lcm-logger %.0f msg/s\n", best_samara, best_lcm);
  }
  fs::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
