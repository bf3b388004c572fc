// `samara dashboard` under load, on host-only multicast (ttl=0), with
// browsers attached (stream clients reading /api/stream):
//  stream: the worst real bench traffic — force_torque_t 7000 Hz,
//    turntable_state_t 1000 Hz, power_t 1000 Hz — for --duration-s;
//  sim: `samara drive datasets/rigs/sim_wing.toml --time-scale 10` to the
//    end of its schedule (≈ 10.6k messages/s for 14 s; drive's
//    session_info_t carries the rig file, so the live reduction runs).
// Prints, per mode, the dashboard's CPU (its own /proc counters over the
// run, in % of one core), the messages it lost (published − counted in its
// /api/state, and the sequence gaps it saw), the event rate each client
// got, and its memory (peak RSS, and the bound its buffers are sized for).
// Exits non-zero when a run loses a message or takes more than --max-cpu.
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "samara/force_torque_t.hpp"
#include "samara/power_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/apps/dashboard/dashboard_cli_util.h"

namespace {

using samara::dashboard::testing::DashboardProcess;
using samara::dashboard::testing::json;
using samara::dashboard::testing::ReadStream;
using samara::logio::testing::Child;
using samara::logio::testing::ReadText;
namespace fs = std::filesystem;

int64_t WallUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// utime + stime of a process [s].
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double ticks = 0;
  for (int k = 3; k <= 15 && fields >> f; ++k) {
    if (k == 14 || k == 15) ticks += std::stod(f);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

long StatusKb(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

pid_t PidOfDashboard(const std::string& url) {
  // The `samara dashboard` child of this process that listens to `url`.
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmd(e.path() / "cmdline");
    std::string c((std::istreambuf_iterator<char>(cmd)), {});
    std::ifstream st(e.path() / "stat");
    std::string s((std::istreambuf_iterator<char>(st)), {});
    const size_t close = s.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(s.substr(close + 2));
    std::string state, ppid;
    fields >> state >> ppid;
    if (std::stoi(ppid) == getpid() &&
        c.find(std::string("dashboard") + '\0') != std::string::npos &&
        c.find(url + '\0') != std::string::npos) {
      return static_cast<pid_t>(std::stoi(name));
    }
  }
  return -1;
}

struct Clients {
  std::vector<std::thread> threads;
  std::vector<double> rates;
  std::vector<size_t> events;
  Clients(int port, int n, double seconds) : rates(n), events(n) {
    for (int k = 0; k < n; ++k) {
      threads.emplace_back([=, this] { events[k] = ReadStream(port, seconds, &rates[k]).size(); });
    }
  }
  void Join() {
    for (auto& t : threads) t.join();
  }
  double MinRate() const {
    return rates.empty() ? 0 : *std::min_element(rates.begin(), rates.end());
  }
};

struct Outcome {
  double cpu_percent = 0;
  int64_t lost = 0;
};

void PrintDashboard(const json& s, pid_t pid, const Clients& clients) {
  std::printf(
      "  dashboard: %llu messages counted, %llu sequence gaps, %llu undecodable; peak RSS %.1f MiB "
      "(buffers bounded at %.1f MiB)\n",
      s["dashboard"]["messages"].get<unsigned long long>(),
      [&] {
        unsigned long long lost = 0;
        for (const auto& [name, c] : s["channels"].items())
          lost += c["lost"].get<unsigned long long>();
        return lost;
      }(),
      s["dashboard"]["decode_errors"].get<unsigned long long>(), StatusKb(pid, "VmHWM") / 1024.0,
      s["dashboard"]["memory_bound_bytes"].get<double>() / (1 << 20));
  std::printf("  %zu stream clients: min %.1f events/s", clients.rates.size(), clients.MinRate());
  for (size_t k = 0; k < clients.rates.size(); ++k)
    std::printf("%s%.1f", k == 0 ? " (" : ", ", clients.rates[k]);
  std::printf(")\n");
}

Outcome RunStream(const std::string& url, const fs::path& dir, double seconds, int n_clients) {
  DashboardProcess dash(dir, "stream", {"--url", url, "--listen", "127.0.0.1:0"});
  if (dash.port() <= 0) {
    std::fprintf(stderr, "dashboard did not start: %s\n", dash.err().c_str());
    std::exit(1);
  }
  const pid_t pid = PidOfDashboard(url);
  samara::bus::LcmBus bus(url);
  samara::force_torque_t ft{};
  ft.num_gauges = 6;
  ft.gauge_volts.assign(6, 0.25);
  samara::turntable_state_t ts{};
  samara::power_t pw{};
  uint64_t n_ft = 0, n_ts = 0, n_pw = 0;
  Clients clients(dash.port(), n_clients, seconds + 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double cpu0 = CpuSeconds(pid);
  const auto t0 = std::chrono::steady_clock::now();
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const int64_t ticks = static_cast<int64_t>(seconds * 1000);
  for (int64_t tick = 1; tick <= ticks; ++tick) {
    const int64_t now = WallUs();
    while (n_ft < static_cast<uint64_t>(7 * tick)) {
      ft.utime = ft.receive_utime = now;
      ft.sequence = static_cast<int32_t>(n_ft++);
      ft.force[2] = 0.001 * (n_ft % 100);
      (void)bus.Publish(samara::channels::kForceTorque, ft);
    }
    ts.utime = ts.receive_utime = now;
    ts.rate_rad_per_s = 10.0;
    (void)bus.Publish(samara::channels::kTurntableState, ts);
    ++n_ts;
    pw.utime = pw.receive_utime = now;
    pw.sequence = static_cast<int32_t>(n_pw++);
    pw.voltage_V = 12.0;
    pw.current_A = 1.5;
    (void)bus.Publish(samara::channels::kPower, pw);
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = CpuSeconds(pid) - cpu0;
  clients.Join();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const json s = dash.State();
  const uint64_t got_ft = s["channels"]["SAMARA_FT"]["count"],
                 got_ts = s["channels"]["SAMARA_TURNTABLE_STATE"]["count"],
                 got_pw = s["channels"]["SAMARA_POWER"]["count"];
  Outcome o;
  o.cpu_percent = 100 * cpu / wall;
  o.lost =
      static_cast<int64_t>(n_ft + n_ts + n_pw) - static_cast<int64_t>(got_ft + got_ts + got_pw);
  std::printf(
      "stream: published %llu in %.1f s = %.0f msg/s (FT %llu, turntable %llu, power %llu)\n",
      static_cast<unsigned long long>(n_ft + n_ts + n_pw), wall, (n_ft + n_ts + n_pw) / wall,
      static_cast<unsigned long long>(n_ft), static_cast<unsigned long long>(n_ts),
      static_cast<unsigned long long>(n_pw));
  std::printf(
      "  lost %lld (FT %lld, turntable %lld, power %lld); dashboard CPU %.2f s over %.1f s = %.1f "
      "%% of one core\n",
      static_cast<long long>(o.lost), static_cast<long long>(n_ft - got_ft),
      static_cast<long long>(n_ts - got_ts), static_cast<long long>(n_pw - got_pw), cpu, wall,
      o.cpu_percent);
  PrintDashboard(s, pid, clients);
  dash.Stop();
  return o;
}

Outcome RunSim(const std::string& url, const fs::path& dir, int n_clients) {
  DashboardProcess dash(dir, "sim", {"--url", url, "--listen", "127.0.0.1:0"});
  if (dash.port() <= 0) std::exit(1);
  const pid_t pid = PidOfDashboard(url);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double cpu0 = CpuSeconds(pid);
  const auto t0 = std::chrono::steady_clock::now();
  Child drive({SAMARA_CLI_PATH, "drive", samara::dashboard::testing::SimWingPath(), "--url", url,
               "--time-scale", "10", "--quiet"},
              (dir / "drive.out").string(), (dir / "drive.err").string());
  Clients clients(dash.port(), n_clients, 13.0);
  const int code = drive.Wait();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = CpuSeconds(pid) - cpu0;
  clients.Join();
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const json s = dash.State();
  // "rig sim_wing: … s on the rig clock (… s wall), N messages on URL"
  const std::string out = ReadText(dir / "drive.out");
  const size_t at = out.find(" messages on ");
  const size_t start = out.rfind(' ', at - 1) + 1;
  const long long published =
      at == std::string::npos ? -1 : std::stoll(out.substr(start, at - start));
  const long long counted = s["dashboard"]["messages"].get<long long>();
  Outcome o;
  o.cpu_percent = 100 * cpu / wall;
  o.lost = code == 0 && published >= 0 ? published - counted : -1;
  std::printf(
      "sim: samara drive sim_wing.toml --time-scale 10: exit %d, %lld messages in %.1f s = %.0f "
      "msg/s\n",
      code, published, wall, published / wall);
  std::printf(
      "  lost %lld; dashboard CPU %.2f s over %.1f s = %.1f %% of one core; live estimates: %s\n",
      o.lost, cpu, wall, o.cpu_percent,
      s["estimates"].is_object()
          ? fmt::format("{} points, C_T {}", s["estimates"]["n_points"].dump(),
                        s["estimates"]["C_T"].dump())
                .c_str()
          : "none");
  PrintDashboard(s, pid, clients);
  dash.Stop();
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"samara dashboard under the worst bench traffic and a simulated run at 10x"};
  std::string mode = "all";
  double duration_s = 30;
  int port = 7690, clients = 4;
  double max_cpu = 15.0;
  app.add_option("--mode", mode, "stream | sim | all")->capture_default_str();
  app.add_option("--duration-s", duration_s, "stream run length [s]")->capture_default_str();
  app.add_option("--clients", clients, "stream clients reading /api/stream")->capture_default_str();
  app.add_option("--port", port, "multicast port (host-only, ttl=0)")->capture_default_str();
  app.add_option("--max-cpu", max_cpu, "fail above this CPU [% of one core]")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const fs::path dir = samara::logio::testing::MakeTempDir("bench-dashboard");
  int failures = 0;
  auto check = [&](const Outcome& o) {
    if (o.lost != 0 || o.cpu_percent > max_cpu) ++failures;
  };
  if (mode == "stream" || mode == "all") {
    check(RunStream(fmt::format("udpm://239.255.76.67:{}?ttl=0", port), dir, duration_s, clients));
  }
  if (mode == "sim" || mode == "all") {
    check(RunSim(fmt::format("udpm://239.255.76.67:{}?ttl=0", port + 1), dir, clients));
  }
  std::printf("%s\n", failures == 0 ? "PASS: no loss, CPU within the limit" : "FAIL");
  fs::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
