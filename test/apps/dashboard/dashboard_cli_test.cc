// `samara dashboard` as the operator runs it, against `samara drive` of the
// simulated wing rig on host-only multicast: /api/state says what drive
// published (exactly, once the run is over), the stream keeps ≥ 5 events a
// second for many clients while others stop reading, the LCM side loses
// nothing meanwhile, a replay through lcm-logplayer gives the same live
// estimates, and the HTTP contract holds for the command as shipped.
#include <sys/wait.h>

#include <cmath>

#include <gtest/gtest.h>

#include "lib/reduction/window_reduction.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "test/apps/dashboard/dashboard_cli_util.h"

namespace samara::dashboard::testing {
namespace {

constexpr char kPhaseNames[][8] = {"rest", "settle", "measure", "done"};

// The offline reduction and fit of what the listener recorded, as
// `samara reduce` + `samara sysid ctcq` would compute them.
sysid::ThrustTorqueFit OfflineFit(Listener& l, std::vector<sysid::ThrustTorquePoint>* points) {
  std::lock_guard<std::mutex> lock(l.mu);
  std::vector<reduction::PhaseMarker> markers;
  for (const auto& m : l.markers) {
    reduction::PhaseMarker p;
    p.utime = m.utime;
    p.step = m.step;
    p.config = m.config;
    p.setpoint_rate_rad_per_s = m.setpoint_rate_rad_per_s;
    p.phase = static_cast<reduction::Phase>(m.phase);
    markers.push_back(p);
  }
  std::vector<reduction::WrenchSample> wrench;
  for (const auto& m : l.ft) {
    wrench.push_back(
        {m.utime, {m.force[0], m.force[1], m.force[2], m.torque[0], m.torque[1], m.torque[2]}});
  }
  std::vector<reduction::RateSample> rate;
  for (const auto& m : l.tt) rate.push_back({m.utime, m.rate_rad_per_s});
  auto by_time = [](const auto& a, const auto& b) { return a.utime < b.utime; };
  std::stable_sort(wrench.begin(), wrench.end(), by_time);
  std::stable_sort(rate.begin(), rate.end(), by_time);
  reduction::LoadCellGeometry g;  // sim_wing.toml [sim.load_cell]
  g.thrust_axis = reduction::kTx;
  g.arm_m = 0.150;
  auto r = reduction::ReduceMeasureWindows(markers, wrench, rate, {}, {}, g);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  points->clear();
  if (r.ok()) {
    for (const auto& p : r->points)
      points->push_back({p.omega_rad_per_s.mean, p.thrust_N.mean, p.torque_Nm.mean});
  }
  auto fit = sysid::FitThrustTorqueCoefficients(*points);
  EXPECT_TRUE(fit.ok());
  return fit.ok() ? *fit : sysid::ThrustTorqueFit{};
}

TEST(DashboardCli, FollowsASimulatedRunAndItsReplay) {
  const std::string url = "udpm://239.255.76.67:7721?ttl=0";
  const fs::path dir = samara::logio::testing::MakeTempDir("dashboard-cli");
  Listener listener(url);
  ASSERT_TRUE(listener.good());
  DashboardProcess dash(dir, "live", {"--url", url, "--listen", "127.0.0.1:0"});
  ASSERT_GT(dash.port(), 0) << dash.err();
  EXPECT_EQ(dash.host(), "127.0.0.1");
  const fs::path log = dir / "run.lcm";
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--rig", SimWingPath(),
                "--status-s", "0"},
               (dir / "log.out").string(), (dir / "log.err").string());
  ASSERT_TRUE(WaitFor(
      [&] { return ReadText(dir / "log.err").find("recording") != std::string::npos; }, 20));
  Child drive(
      {SAMARA_CLI_PATH, "drive", SimWingPath(), "--url", url, "--time-scale", "10", "--quiet"},
      (dir / "drive.out").string(), (dir / "drive.err").string());

  // Mid-run, 0.5 s into a MEASURE window: the dashboard shows the phase,
  // the setpoint on the wire and the rate drive is publishing.
  ASSERT_TRUE(WaitFor(
      [&] {
        std::lock_guard<std::mutex> l(listener.mu);
        if (listener.markers.empty()) return false;
        const auto& m = listener.markers.back();
        const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                                std::chrono::steady_clock::now().time_since_epoch())
                                .count();
        return m.phase == samara::run_marker_t::PHASE_MEASURE && m.step >= 1 &&
               now - listener.marker_receive_us.back() > 500000;
      },
      60))
      << ReadText(dir / "drive.err");
  bool matched = false;
  for (int attempt = 0; attempt < 10 && !matched; ++attempt) {
    const json s = dash.State();
    std::lock_guard<std::mutex> l(listener.mu);
    const auto& m = listener.markers.back();
    const auto& tt = listener.tt.back();
    matched = s["config"] == m.config && s["step"] == m.step &&
              s["phase"] == kPhaseNames[m.phase] &&
              s["turntable_commanded_rad_per_s"] == tt.commanded_rate_rad_per_s &&
              std::abs(s["turntable_rate_rad_per_s"].get<double>() - tt.rate_rad_per_s) < 0.05 &&
              s["setpoint_rate_rad_per_s"] == m.setpoint_rate_rad_per_s &&
              s["progress"]["planned_steps"] == m.planned_steps &&
              s["progress"]["phase_planned_s"] == m.planned_duration_s &&
              s["progress"]["eta_wall_s"].is_number() && s["progress"]["eta_wall_s"] > 0.0 &&
              s["progress"]["run_remaining_s"] > s["progress"]["phase_remaining_s"];
    if (!matched) {
      ADD_FAILURE() << "attempt " << attempt << ": " << s["config"] << " " << s["step"] << " "
                    << s["phase"] << " " << s["turntable_rate_rad_per_s"] << " vs " << m.config
                    << " " << m.step << " " << kPhaseNames[m.phase] << " " << tt.rate_rad_per_s;
    }
  }
  EXPECT_TRUE(matched);

  // Many clients at once, two of which never read: every reader keeps
  // ≥ 5 events a second.
  std::vector<int> stalled = {StalledStreamClient(dash.port()), StalledStreamClient(dash.port())};
  constexpr int kClients = 12;
  std::vector<double> rates(kClients);
  std::vector<size_t> counts(kClients);
  std::vector<std::thread> clients;
  for (int k = 0; k < kClients; ++k) {
    clients.emplace_back([&, k] { counts[k] = ReadStream(dash.port(), 3.0, &rates[k]).size(); });
  }
  for (auto& t : clients) t.join();
  for (int k = 0; k < kClients; ++k) {
    EXPECT_GE(rates[k], 5.0) << "client " << k << ": " << counts[k] << " events";
    EXPECT_GE(counts[k], 10u) << "client " << k;
  }

  ASSERT_EQ(drive.Wait(), 0) << ReadText(dir / "drive.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // last windows reduced
  const json s = dash.State();
  for (int fd : stalled) close(fd);
  {
    // Everything drive published reached the dashboard, in spite of the
    // stalled clients: drive's own sample counters (its last device_status)
    // and the dashboard's message counts agree.
    const json& ch = s["channels"];
    const uint64_t ft_published = s["devices"]["load_cell"]["samples"];
    const uint64_t tt_published = s["devices"]["turntable"]["samples"];
    EXPECT_GT(ft_published, 100000u);
    EXPECT_EQ(ch["SAMARA_FT"]["count"].get<uint64_t>(), ft_published);
    EXPECT_EQ(ch["SAMARA_FT"]["lost"], 0);
    EXPECT_EQ(ch["SAMARA_TURNTABLE_STATE"]["count"].get<uint64_t>(), tt_published);
    // The test's own listener got the same, so the values can be compared.
    std::lock_guard<std::mutex> l(listener.mu);
    ASSERT_EQ(listener.ft.size(), ft_published) << "the test's LCM listener lost messages";
    ASSERT_EQ(listener.tt.size(), tt_published) << "the test's LCM listener lost messages";
    EXPECT_EQ(ch["SAMARA_RUN_MARKER"]["count"].get<size_t>(), listener.markers.size());
    const auto& ft = listener.ft.back();
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(s["force_N"][a].get<double>(), ft.force[a]);
      EXPECT_EQ(s["torque_Nm"][a].get<double>(), ft.torque[a]);
    }
    EXPECT_EQ(s["turntable_rate_rad_per_s"].get<double>(), listener.tt.back().rate_rad_per_s);
    EXPECT_EQ(s["phase"], "done");
    EXPECT_EQ(s["dashboard"]["decode_errors"], 0);
    EXPECT_EQ(s["rig"]["geometry"]["thrust_axis"], "Tx");
    // The rig is drive's own announcement.
    ASSERT_FALSE(listener.sessions.empty());
    EXPECT_EQ(s["rig"]["source"], "SAMARA_SESSION");
    EXPECT_EQ(s["rig"]["session_id"], listener.sessions.back().session_id);
    EXPECT_EQ(s["rig"]["name"], "sim_wing");
    EXPECT_EQ(s["progress"]["run_remaining_s"], 0.0);
  }
  // The live estimates are those of the recorded run.
  std::vector<sysid::ThrustTorquePoint> points;
  const sysid::ThrustTorqueFit offline = OfflineFit(listener, &points);
  const json& e = s["estimates"];
  ASSERT_FALSE(e.is_null());
  ASSERT_EQ(e["n_points"], 5) << e.dump();
  ASSERT_FALSE(e["C_T"].is_null()) << e.dump();
  EXPECT_NEAR(e["C_T"]["value"].get<double>(), offline.C_T.value, 1e-9 * offline.C_T.value);
  EXPECT_NEAR(e["C_T"]["se"].get<double>(), offline.C_T.se, 1e-6 * offline.C_T.se);
  EXPECT_NEAR(e["C_Q"]["value"].get<double>(), offline.C_Q.value, 1e-9 * offline.C_Q.value);
  for (size_t k = 0; k < points.size(); ++k) {
    EXPECT_NEAR(e["points"][k]["omega_rad_per_s"].get<double>(), points[k].omega_rad_per_s, 1e-9);
  }

  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), 0);
  EXPECT_EQ(dash.Stop(SIGINT), 0) << dash.err();
  EXPECT_NE(dash.out().find("samara dashboard: "), std::string::npos) << dash.out();
  EXPECT_NE(dash.out().find(" messages (0 lost by sequence, 0 undecodable)"), std::string::npos)
      << dash.out();

  // The recorded log, replayed by lcm-logplayer to another dashboard,
  // gives the same estimates: its rig comes from the log.
  const std::string url2 = "udpm://239.255.76.67:7722?ttl=0";
  DashboardProcess replay(dir, "replay", {"--url", url2, "--listen", "127.0.0.1:0"});
  ASSERT_GT(replay.port(), 0) << replay.err();
  Child player({LCM_LOGPLAYER_PATH, "--lcm-url=" + url2, log.string()});
  EXPECT_EQ(player.Wait(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const json r = replay.State();
  EXPECT_FALSE(r["rig"]["geometry"].is_null()) << r["rig"].dump();
  ASSERT_FALSE(r["estimates"].is_null());
  EXPECT_EQ(r["estimates"]["n_points"], 5);
  ASSERT_FALSE(r["estimates"]["C_T"].is_null()) << r["estimates"].dump();
  EXPECT_NEAR(r["estimates"]["C_T"]["value"].get<double>(), e["C_T"]["value"].get<double>(),
              1e-12 * std::abs(e["C_T"]["value"].get<double>()));
  EXPECT_EQ(r["channels"]["SAMARA_FT"]["lost"], 0);
  EXPECT_EQ(replay.Stop(SIGTERM), 0) << replay.err();
  fs::remove_all(dir);
}

TEST(DashboardCli, TheHttpContractOfTheShippedCommand) {
  const fs::path dir = samara::logio::testing::MakeTempDir("dashboard-http");
  DashboardProcess dash(dir, "http", {"--url", "memq://", "--listen", "127.0.0.1:0"});
  ASSERT_GT(dash.port(), 0) << dash.err();
  auto c = dash.Client();
  EXPECT_EQ(c.Get("/")->status, 200);
  EXPECT_EQ(c.Get("/api/state")->status, 200);
  EXPECT_TRUE(dash.State().contains("channels"));
  EXPECT_EQ(c.Get("/nope")->status, 404);
  std::vector<httplib::Result> writes;
  writes.push_back(c.Post("/api/state", "x", "text/plain"));
  writes.push_back(c.Put("/", "x", "text/plain"));
  writes.push_back(c.Delete("/api/stream"));
  writes.push_back(c.Patch("/api/state", "x", "text/plain"));
  for (auto& r : writes) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 405);
  }
  for (const char* path : {"/assets/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd"}) {
    const std::string res = RawRequest(
        "127.0.0.1", dash.port(),
        std::string("GET ") + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(dash.port()) +
            "\r\nConnection: close\r\n\r\n");
    EXPECT_TRUE(res.rfind("HTTP/1.1 400", 0) == 0 || res.rfind("HTTP/1.1 404", 0) == 0)
        << res.substr(0, 60);
    EXPECT_EQ(res.find("root:"), std::string::npos);
  }
  double rate = 0;
  ReadStream(dash.port(), 2.0, &rate);
  EXPECT_GE(rate, 5.0);
  EXPECT_EQ(dash.Stop(SIGTERM), 0) << dash.err();
  fs::remove_all(dir);
}

TEST(DashboardCli, ListensOnLoopback8080UnlessTold) {
  if (std::getenv("SAMARA_IN_NETNS") == nullptr ||
      std::string(std::getenv("SAMARA_IN_NETNS")) != "1") {
    GTEST_SKIP()
        << "port 8080 is only known free in a private network namespace (scripts/netns-run.sh)";
  }
  const fs::path dir = samara::logio::testing::MakeTempDir("dashboard-default");
  {
    DashboardProcess dash(dir, "default", {"--url", "memq://"});
    ASSERT_EQ(dash.port(), 8080) << dash.err();
    EXPECT_EQ(dash.host(), "127.0.0.1");
    EXPECT_EQ(dash.err().find("warning"), std::string::npos) << dash.err();
    EXPECT_NE(
        RawRequest("127.0.0.1", 8080,
                   "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1:8080\r\nConnection: close\r\n\r\n")
            .rfind("HTTP/1.1 200", 0),
        std::string::npos);
    // Bound to 127.0.0.1 only: another address of the host is not served.
    EXPECT_EQ(RawRequest("127.0.0.2", 8080, "GET / HTTP/1.1\r\nHost: 127.0.0.2:8080\r\n\r\n"), "");
    EXPECT_EQ(dash.Stop(), 0);
  }
  {
    // A wider address only when given, and then with a warning.
    DashboardProcess wide(dir, "wide", {"--url", "memq://", "--listen", "0.0.0.0:0"});
    ASSERT_GT(wide.port(), 0) << wide.err();
    EXPECT_NE(wide.err().find("warning: listening on 0.0.0.0"), std::string::npos) << wide.err();
    // Answered to the names it listens as; a Host it was not told of is 421
    // (a page on another origin rebinding its name to this address).
    EXPECT_EQ(RawRequest("127.0.0.2", wide.port(),
                         "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1:" +
                             std::to_string(wide.port()) + "\r\nConnection: close\r\n\r\n")
                  .rfind("HTTP/1.1 200", 0),
              0u);
    EXPECT_EQ(RawRequest("127.0.0.2", wide.port(),
                         "GET /api/state HTTP/1.1\r\nHost: rig-pc:" + std::to_string(wide.port()) +
                             "\r\nConnection: close\r\n\r\n")
                  .rfind("HTTP/1.1 421", 0),
              0u);
    EXPECT_EQ(wide.Stop(), 0);
  }
  {
    // --allow-host adds a name (the rig PC's, for a page read over the LAN).
    DashboardProcess named(dir, "named",
                           {"--url", "memq://", "--listen", "0.0.0.0:0", "--allow-host", "rig-pc"});
    ASSERT_GT(named.port(), 0) << named.err();
    const auto get = [&](const std::string& host) {
      return RawRequest("127.0.0.2", named.port(),
                        "GET /api/state HTTP/1.1\r\nHost: " + host + ":" +
                            std::to_string(named.port()) + "\r\nConnection: close\r\n\r\n");
    };
    EXPECT_EQ(get("rig-pc").rfind("HTTP/1.1 200", 0), 0u);
    EXPECT_EQ(get("RIG-PC").rfind("HTTP/1.1 200", 0), 0u);
    EXPECT_EQ(get("evil.example").rfind("HTTP/1.1 421", 0), 0u);
    EXPECT_EQ(named.Stop(), 0);
  }
  fs::remove_all(dir);
}

TEST(DashboardCli, BadOptionsAreClearErrors) {
  const fs::path dir = samara::logio::testing::MakeTempDir("dashboard-bad");
  auto run = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH, "dashboard", "--url", "memq://"};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv, (dir / "out").string(), (dir / "err").string());
    const int code = c.Wait();
    return std::make_pair(code, ReadText(dir / "err"));
  };
  auto [code, err] = run({"--listen", "8080"});
  EXPECT_EQ(code, 2);
  EXPECT_EQ(err,
            "samara: dashboard: --listen: '8080': expected HOST:PORT, e.g. 127.0.0.1:8080 (see "
            "samara dashboard --help)\n");
  auto [code2, err2] = run({"--listen", "127.0.0.1:70000"});
  EXPECT_EQ(code2, 2);
  EXPECT_NE(err2.find("0..65535"), std::string::npos) << err2;
  // A port already taken.
  DashboardProcess first(dir, "first", {"--url", "memq://", "--listen", "127.0.0.1:0"});
  ASSERT_GT(first.port(), 0);
  auto [code3, err3] = run({"--listen", "127.0.0.1:" + std::to_string(first.port())});
  EXPECT_EQ(code3, 1);
  EXPECT_NE(err3.find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
            std::string::npos)
      << err3;
  EXPECT_EQ(first.Stop(), 0);
  EXPECT_EQ(run({"--help"}).first, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace samara::dashboard::testing
