// The dashboard's rolling state, fed message by message in-process: what
// /api/state says must be what was fed (counts, losses, latest values,
// plot means, progress, estimates), and stay bounded whatever is fed.
#include "lib/dashboard/dashboard_state.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "lib/reduction/window_reduction.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "test/lib/dashboard/synthetic_run.h"

namespace samara::dashboard {
namespace {

using nlohmann::json;
using testing::kT0;
using testing::SyntheticRun;

json State(DashboardState& s, int64_t wall) { return json::parse(s.Update(wall)->json); }

std::string SimWingText() {
  std::ifstream in(std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

samara::session_info_t Session(const std::string& rig_text) {
  samara::session_info_t m{};
  m.utime = kT0;
  m.session_id = 42;
  m.software_version = "test";
  m.hostname = "bench-host";
  m.pid = 1234;
  m.command = "drive";
  m.rig_name = "sim_wing";
  m.rig_file_name = "sim_wing.toml";
  m.rig_file_toml = rig_text;
  return m;
}

samara::force_torque_t Ft(int64_t utime, int32_t sequence, double fx) {
  samara::force_torque_t m{};
  m.utime = m.receive_utime = utime;
  m.sequence = sequence;
  m.force[0] = fx;
  m.force[1] = 0.25;
  m.force[2] = -1.5;
  m.torque[0] = 0.01;
  m.torque[1] = -0.02;
  m.torque[2] = 0.003;
  m.num_gauges = 0;
  return m;
}

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(DashboardState, CountsLossesAndLatestValues) {
  DashboardState s;
  // 100 samples at 1 kHz with sequences 10..14 missing: 5 lost.
  int fed = 0;
  for (int k = 0; k < 100; ++k) {
    if (k >= 10 && k < 15) continue;
    s.OnMessage("SAMARA_FT", Ft(kT0 + k * 1000, k, 0.1 * k), kT0 + k * 1000);
    ++fed;
  }
  json j = State(s, kT0 + 100000);
  const json& ft = j["channels"]["SAMARA_FT"];
  EXPECT_EQ(ft["count"], fed);
  EXPECT_EQ(ft["lost"], 5);
  EXPECT_TRUE(ft["lost_recent"]);
  EXPECT_FALSE(ft["stale"]);
  EXPECT_NEAR(ft["rate_Hz"].get<double>(), (fed - 1) / 0.099, 1e-6);
  EXPECT_EQ(j["force_N"][0].get<double>(), 0.1 * 99);
  EXPECT_EQ(j["force_N"][1].get<double>(), 0.25);
  EXPECT_EQ(j["torque_Nm"][2].get<double>(), 0.003);
  EXPECT_EQ(j["utime"], kT0 + 99000);
  EXPECT_TRUE(j["turntable_rate_rad_per_s"].is_null());
  EXPECT_TRUE(j["power_W"].is_null());  // no sensor: null, not 0
  EXPECT_TRUE(j["estimates"].is_null());
  EXPECT_EQ(j["dashboard"]["messages"], fed);

  // 20 s later nothing came: stale, and the loss no longer highlighted.
  j = State(s, kT0 + 20'000'000);
  EXPECT_TRUE(j["channels"]["SAMARA_FT"]["stale"]);
  EXPECT_FALSE(j["channels"]["SAMARA_FT"]["lost_recent"]);
  EXPECT_EQ(j["channels"]["SAMARA_FT"]["lost"], 5);
  EXPECT_LT(j["channels"]["SAMARA_FT"]["rate_Hz"].get<double>(), 100.0);
}

TEST(DashboardState, RatesArePerSecondOfTheRigClockAsSamaraLogReportsThem) {
  // A 1 kHz load cell of a simulated bench at --time-scale 10: one sample
  // per ms of its clock, ten per ms of the host's.
  DashboardState s;
  json j;
  for (int k = 0; k < 20000; ++k) {
    const int64_t rx = kT0 + k * 100;
    s.OnMessage("SAMARA_FT", Ft(kT0 + k * 1000, k, 0.0), rx);
    if (k % 1000 == 999) j = State(s, rx);
  }
  const json& ft = j["channels"]["SAMARA_FT"];
  EXPECT_EQ(ft["clock"], "rig");
  EXPECT_NEAR(ft["rate_Hz"].get<double>(), 1000.0, 1.0);
  EXPECT_NEAR(ft["rate_wall_Hz"].get<double>(), 10000.0, 10.0);
  EXPECT_TRUE(j["progress"].is_null());  // no run marker yet
  // A channel of another type has no clock of its own: host rates.
  const uint8_t byte = 0;
  for (int k = 0; k < 100; ++k) s.OnEncoded("OTHER", &byte, 1, kT0 + 2'000'000 + k * 10000);
  j = State(s, kT0 + 3'000'000);
  EXPECT_EQ(j["channels"]["OTHER"]["clock"], "host");
  EXPECT_NEAR(j["channels"]["OTHER"]["rate_Hz"].get<double>(), 100.0, 1.0);
}

TEST(DashboardState, SequenceWrapIsNotALossAndARestartIsNotEither) {
  DashboardState s;
  const int32_t seqs[] = {2147483646, 2147483647, -2147483648, -2147483647, 5, 6};
  for (int k = 0; k < 6; ++k)
    s.OnMessage("SAMARA_FT", Ft(kT0 + k * 1000, seqs[k], 0), kT0 + k * 1000);
  EXPECT_EQ(State(s, kT0 + 10000)["channels"]["SAMARA_FT"]["lost"], 0);
}

TEST(DashboardState, EncodedAndTypedFeedsGiveTheSameState) {
  DashboardState typed, encoded;
  SyntheticRun run;
  run.omegas = {10.0, 20.0};
  auto session = Session(SimWingText());
  typed.OnMessage("SAMARA_SESSION", session, kT0);
  auto bytes = Encode(session);
  encoded.OnEncoded("SAMARA_SESSION", bytes.data(), bytes.size(), kT0);
  for (const auto& e : run.Events()) {
    testing::Feed(typed, e);
    std::vector<uint8_t> b;
    const char* ch = "";
    switch (e.kind) {
      case SyntheticRun::Event::kMarker:
        b = Encode(e.marker);
        ch = "SAMARA_RUN_MARKER";
        break;
      case SyntheticRun::Event::kFt:
        b = Encode(e.ft);
        ch = "SAMARA_FT";
        break;
      case SyntheticRun::Event::kTt:
        b = Encode(e.tt);
        ch = "SAMARA_TURNTABLE_STATE";
        break;
    }
    encoded.OnEncoded(ch, b.data(), b.size(), e.utime);
  }
  for (int64_t wall : {run.EndUtime(), run.EndUtime() + 500000, run.EndUtime() + 900000}) {
    EXPECT_EQ(typed.Update(wall)->json, encoded.Update(wall)->json);
  }
}

TEST(DashboardState, PlotBinsAreMeansOfTheirSamples) {
  DashboardOptions o;
  o.bin_s = 0.05;
  DashboardState s(o);
  // Ten samples in one 50 ms bin, fx = 1..10; then one 200 ms later so the
  // bin is complete.
  const int64_t bin_start = (kT0 / 50000 + 1) * 50000;
  for (int k = 0; k < 10; ++k)
    s.OnMessage("SAMARA_FT", Ft(bin_start + k * 1000, k, k + 1.0), bin_start);
  samara::turntable_state_t tt{};
  tt.utime = bin_start + 2000;
  tt.rate_rad_per_s = 3.0;
  tt.commanded_rate_rad_per_s = 3.5;
  s.OnMessage("SAMARA_TURNTABLE_STATE", tt, bin_start);
  s.OnMessage("SAMARA_FT", Ft(bin_start + 200000, 10, 0.0), bin_start);
  json j = State(s, bin_start + 300000);
  const json& series = j["series"];
  ASSERT_TRUE(series["bin"].is_array());
  int found = -1;
  for (size_t k = 0; k < series["bin"].size(); ++k) {
    if (series["bin"][k] == bin_start / 50000) found = static_cast<int>(k);
  }
  ASSERT_GE(found, 0) << series.dump();
  EXPECT_DOUBLE_EQ(series["fx"][found].get<double>(), 5.5);
  EXPECT_DOUBLE_EQ(series["fz"][found].get<double>(), -1.5);
  EXPECT_DOUBLE_EQ(series["rate"][found].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(series["commanded"][found].get<double>(), 3.5);
  EXPECT_TRUE(series["power"][found].is_null());
  EXPECT_TRUE(series["thrust"][found].is_null());  // no rig geometry yet
  // The next snapshot carries only bins completed since.
  json next = State(s, bin_start + 400000);
  for (const json& id : next["series"]["bin"]) EXPECT_GT(id.get<int64_t>(), bin_start / 50000);
  // The history has the bin too.
  json h = json::parse(*s.HistoryJson());
  bool in_history = false;
  for (const json& id : h["series"]["bin"]) in_history = in_history || id == bin_start / 50000;
  EXPECT_TRUE(in_history);
  EXPECT_EQ(h["window_s"], 60.0);
}

TEST(DashboardState, HistoryKeepsOnlyTheWindow) {
  DashboardOptions o;
  o.window_s = 10.0;
  o.bin_s = 0.1;
  DashboardState s(o);
  for (int k = 0; k < 300; ++k) {  // 30 s of samples at 10 Hz
    s.OnMessage("SAMARA_FT", Ft(kT0 + k * 100000, k, k), kT0 + k * 100000);
  }
  s.Update(kT0 + 30'000'000);
  json h = json::parse(*s.HistoryJson());
  const json& bins = h["series"]["bin"];
  ASSERT_FALSE(bins.empty());
  EXPECT_LE(bins.size(), 100u);
  const int64_t newest = (kT0 + 299 * 100000) / 100000;
  EXPECT_GT(bins.front().get<int64_t>(), newest - 100);
  EXPECT_EQ(bins.back().get<int64_t>(), newest - 2);
}

TEST(DashboardState, PowerFromTheSensorElseTheSupply) {
  DashboardState s;
  samara::supply_state_t sup{};
  sup.utime = kT0;
  sup.channel = 1;
  sup.measured_voltage_V = 12.0;
  sup.measured_current_A = 0.5;
  sup.output_on = 1;
  s.OnMessage("SAMARA_SUPPLY_STATE", sup, kT0);
  json j = State(s, kT0 + 1000);
  EXPECT_EQ(j["voltage_V"], 12.0);
  EXPECT_EQ(j["power_W"], 6.0);
  EXPECT_EQ(j["power_source"], "SAMARA_SUPPLY_STATE channel 1");
  samara::power_t p{};
  p.utime = kT0 + 2000;
  p.sequence = 1;
  p.voltage_V = 11.5;
  p.current_A = 2.0;
  s.OnMessage("SAMARA_POWER", p, kT0 + 2000);
  j = State(s, kT0 + 3000);
  EXPECT_EQ(j["voltage_V"], 11.5);
  EXPECT_EQ(j["current_A"], 2.0);
  EXPECT_EQ(j["power_W"], 23.0);
  EXPECT_EQ(j["power_source"], "SAMARA_POWER");
  // The sensor went quiet: back to the supply.
  j = State(s, kT0 + 5'000'000);
  EXPECT_EQ(j["power_source"], "SAMARA_SUPPLY_STATE channel 1");
}

TEST(DashboardState, MalformedAndForeignMessagesAreCountedNeverTrusted) {
  DashboardState s;
  const uint8_t junk[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  s.OnEncoded("SAMARA_FT", junk, sizeof junk, kT0);
  s.OnEncoded("SOMEONE_ELSES", junk, sizeof junk, kT0);
  s.OnEncoded("LCM_SELF_TEST", junk, sizeof junk, kT0);
  // A valid turntable message on the load cell's channel is not a wrench.
  samara::turntable_state_t tt{};
  auto b = Encode(tt);
  s.OnEncoded("SAMARA_FT", b.data(), b.size(), kT0);
  // Random bytes on every channel, and truncations of a valid message.
  std::mt19937_64 rng(3);
  const char* chans[] = {
      "SAMARA_FT",      "SAMARA_TURNTABLE_STATE", "SAMARA_POWER",        "SAMARA_RUN_MARKER",
      "SAMARA_SESSION", "SAMARA_DEVICE_STATUS",   "SAMARA_SUPPLY_STATE", "SAMARA_TACH",
      "SAMARA_LOG_INFO"};
  int bad = 0;
  for (int k = 0; k < 20000; ++k) {
    std::vector<uint8_t> r(rng() % 64);
    for (auto& x : r) x = static_cast<uint8_t>(rng());
    s.OnEncoded(chans[k % 9], r.data(), r.size(), kT0);
    ++bad;
  }
  auto good = Encode(Ft(kT0, 1, 1.0));
  for (size_t n = 0; n < good.size(); ++n) s.OnEncoded("SAMARA_FT", good.data(), n, kT0);
  json j = State(s, kT0 + 1000);
  EXPECT_EQ(j["dashboard"]["decode_errors"].get<int>(), 2 + bad + static_cast<int>(good.size()));
  EXPECT_EQ(j["channels"]["SOMEONE_ELSES"]["count"], 1);
  EXPECT_FALSE(j["channels"].contains("LCM_SELF_TEST"));
  EXPECT_TRUE(j["force_N"].is_null());
}

TEST(DashboardState, TablesAreCapped) {
  DashboardOptions o;
  o.max_channels = 16;
  DashboardState s(o);
  const size_t bound = s.MemoryBoundBytes();
  const uint8_t byte = 0;
  for (int k = 0; k < 1000; ++k) s.OnEncoded("CH_" + std::to_string(k), &byte, 1, kT0);
  json j = State(s, kT0);
  EXPECT_EQ(j["channels"].size(), 17u);  // 16 and "(other)"
  EXPECT_EQ(j["channels"]["(other)"]["count"], 1000 - 16);
  EXPECT_EQ(s.MemoryBoundBytes(), bound);
}

// A foreign publisher beside the rig: its session announcements do not
// replace the rig's, its run markers move neither the phase nor the step,
// and the page says they were there. Once the rig has been silent for
// seconds (it restarted), a new session is the rig.
TEST(DashboardState, AForeignSessionAndItsMarkersAreShownNeverFollowed) {
  DashboardState s;
  SyntheticRun run;  // session 42
  auto rig = Session("");
  s.OnMessage("SAMARA_SESSION", rig, kT0);
  for (const auto& e : run.Events()) {
    if (e.utime > kT0 + 6'500'000) break;  // step 1, in MEASURE
    testing::Feed(s, e);
  }
  s.OnMessage("SAMARA_SESSION", rig, kT0 + 5'900'000);  // the rig announces itself each second
  auto intruder = Session("");
  intruder.session_id = 0x666;
  intruder.rig_name = "forged";
  intruder.hostname = "lan-pc";
  samara::run_marker_t fake{};
  fake.utime = kT0 + 6'400'000;
  fake.step = 9;
  fake.kind = "wing";
  fake.config = "evil";
  fake.phase = samara::run_marker_t::PHASE_DONE;
  fake.session_id = 0x666;
  for (int k = 0; k < 3; ++k) {
    s.OnMessage("SAMARA_SESSION", intruder, kT0 + 6'000'000 + k);
    s.OnMessage("SAMARA_RUN_MARKER", fake, kT0 + 6'000'000 + k);
  }
  json j = State(s, kT0 + 6'500'000);
  EXPECT_EQ(j["rig"]["name"], "sim_wing");
  EXPECT_EQ(j["rig"]["session_id"], 42);
  EXPECT_EQ(j["phase"], "measure");
  EXPECT_EQ(j["step"], 1);
  EXPECT_EQ(j["config"], "w3_b20");
  EXPECT_EQ(j["foreign"]["sessions"], 1);
  EXPECT_EQ(j["foreign"]["session_messages"], 3);
  EXPECT_EQ(j["foreign"]["markers_ignored"], 3);
  EXPECT_NE(j["foreign"]["last_session"].get<std::string>().find("lan-pc"), std::string::npos);
  // The rig silent for 10 s: the next session announced is the rig.
  s.OnMessage("SAMARA_SESSION", intruder, kT0 + 16'000'000);
  j = State(s, kT0 + 16'000'000);
  EXPECT_EQ(j["rig"]["session_id"], 0x666);
}

TEST(DashboardState, ProgressAndEta) {
  DashboardState s;
  SyntheticRun run;  // rest 2 s, then 3 × (settle 1 s + measure 2 s)
  for (const auto& e : run.Events()) {
    if (e.utime > kT0 + 6'500'000) break;  // step 1, 0.5 s into MEASURE (began at 6 s)
    testing::Feed(s, e);
  }
  json j = State(s, kT0 + 6'500'000);
  EXPECT_EQ(j["phase"], "measure");
  EXPECT_EQ(j["step"], 1);
  EXPECT_EQ(j["config"], "w3_b20");
  const json& p = j["progress"];
  EXPECT_EQ(p["planned_steps"], 3);
  EXPECT_NEAR(p["phase_elapsed_s"].get<double>(), 0.5, 1e-3);
  EXPECT_NEAR(p["phase_remaining_s"].get<double>(), 1.5, 1e-3);
  // One step left after this one, at the mean step length so far: step 1
  // began 5 s after step 0.
  EXPECT_NEAR(p["run_remaining_s"].get<double>(), 1.5 + 5.0, 1e-3);
  EXPECT_EQ(j["setpoint_rate_rad_per_s"], 20.0);
}

// `samara run --dashboard` adds the campaign around the run; a plain LCM
// feed has none (null, not zeros).
TEST(DashboardState, CampaignProgressOnlyWhenACampaignSaysSo) {
  DashboardState s;
  EXPECT_TRUE(State(s, kT0)["campaign_progress"].is_null());
  CampaignStatus c;
  c.run = 2;
  c.runs = 29;
  c.config = "w3_b20";
  c.elapsed_wall_s = 12.5;
  s.SetCampaignStatus(c);
  json p = State(s, kT0 + 100'000)["campaign_progress"];
  EXPECT_EQ(p["run"], 2);
  EXPECT_EQ(p["runs"], 29);
  EXPECT_EQ(p["config"], "w3_b20");
  EXPECT_EQ(p["elapsed_wall_s"], 12.5);
  EXPECT_TRUE(p["eta_wall_s"].is_null());  // not known yet
  c.eta_wall_s = 340.0;
  s.SetCampaignStatus(c);
  EXPECT_EQ(State(s, kT0 + 200'000)["campaign_progress"]["eta_wall_s"], 340.0);
}

TEST(DashboardState, EstimatesAfterEachWindowMatchTheOfflineReduction) {
  DashboardState s;
  SyntheticRun run;
  s.OnMessage("SAMARA_SESSION", Session(SimWingText()), kT0);
  std::vector<reduction::PhaseMarker> markers;
  std::vector<reduction::WrenchSample> wrench;
  std::vector<reduction::RateSample> rate;
  int64_t next_update = kT0;
  std::vector<int> points_seen;
  for (const auto& e : run.Events()) {
    testing::Feed(s, e);
    if (e.kind == SyntheticRun::Event::kMarker) {
      reduction::PhaseMarker m;
      m.utime = e.marker.utime;
      m.step = e.marker.step;
      m.config = e.marker.config;
      m.wing = e.marker.wing;
      m.beta_deg = e.marker.beta_deg;
      m.setpoint_rate_rad_per_s = e.marker.setpoint_rate_rad_per_s;
      m.setpoint_voltage_V = e.marker.setpoint_voltage_V;
      m.phase = static_cast<reduction::Phase>(e.marker.phase);
      markers.push_back(m);
    } else if (e.kind == SyntheticRun::Event::kFt) {
      wrench.push_back({e.ft.utime,
                        {e.ft.force[0], e.ft.force[1], e.ft.force[2], e.ft.torque[0],
                         e.ft.torque[1], e.ft.torque[2]}});
    } else {
      rate.push_back({e.tt.utime, e.tt.rate_rad_per_s});
    }
    if (e.utime >= next_update) {
      json j = State(s, e.utime);
      points_seen.push_back(j["estimates"].is_null() ? 0 : j["estimates"]["n_points"].get<int>());
      next_update += 100000;
    }
  }
  json j = State(s, run.EndUtime() + 1'000'000);
  // Windows were reported one at a time, 0 → 1 → 2 → 3.
  EXPECT_EQ(points_seen.front(), 0);
  EXPECT_NE(std::find(points_seen.begin(), points_seen.end(), 1), points_seen.end());
  EXPECT_NE(std::find(points_seen.begin(), points_seen.end(), 2), points_seen.end());
  const json& e = j["estimates"];
  ASSERT_FALSE(e.is_null());
  EXPECT_EQ(e["n_points"], 3);
  EXPECT_EQ(e["config"], "w3_b20");
  ASSERT_FALSE(e["C_T"].is_null()) << e.dump();
  EXPECT_EQ(j["rig"]["geometry"]["thrust_axis"], "Tx");
  EXPECT_EQ(j["rig"]["geometry"]["arm_m"], 0.150);

  // The same as `samara reduce` + `samara sysid ctcq` on the recorded run.
  reduction::LoadCellGeometry g;
  g.thrust_axis = reduction::kTx;
  g.arm_m = 0.150;
  auto reduced = reduction::ReduceMeasureWindows(markers, wrench, rate, {}, {}, g);
  ASSERT_TRUE(reduced.ok()) << reduced.status().ToString();
  std::vector<sysid::ThrustTorquePoint> pts;
  for (const auto& p : reduced->points)
    pts.push_back({p.omega_rad_per_s.mean, p.thrust_N.mean, p.torque_Nm.mean});
  auto fit = sysid::FitThrustTorqueCoefficients(pts);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(e["C_T"]["value"].get<double>(), fit->C_T.value, 1e-12 * std::abs(fit->C_T.value));
  EXPECT_NEAR(e["C_T"]["se"].get<double>(), fit->C_T.se, 1e-9 * fit->C_T.se);
  EXPECT_NEAR(e["C_Q"]["value"].get<double>(), fit->C_Q.value, 1e-12 * std::abs(fit->C_Q.value));
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_NEAR(e["points"][k]["omega_rad_per_s"].get<double>(), pts[k].omega_rad_per_s, 1e-12);
    EXPECT_NEAR(e["points"][k]["thrust_N"].get<double>(), pts[k].thrust_N, 1e-12);
  }
  // And the truth, within the reported uncertainty.
  EXPECT_LT(std::abs(e["C_T"]["value"].get<double>() - testing::kTrueCT),
            4 * e["C_T"]["se"].get<double>());
  EXPECT_LT(std::abs(e["C_Q"]["value"].get<double>() - testing::kTrueCQ),
            4 * e["C_Q"]["se"].get<double>());
  EXPECT_EQ(j["campaign"].size(), 1u);
}

TEST(DashboardState, GeometryThatArrivesLateStillGivesTheEstimates) {
  SyntheticRun run;
  auto feed_run = [&](DashboardState& s) {
    for (const auto& e : run.Events()) testing::Feed(s, e);
    s.Update(run.EndUtime() + 1'000'000);
  };
  DashboardState early, late;
  early.OnMessage("SAMARA_SESSION", Session(SimWingText()), kT0);
  feed_run(early);
  feed_run(late);
  json before = State(late, run.EndUtime() + 1'100'000);
  EXPECT_TRUE(before["estimates"]["C_T"].is_null());
  EXPECT_TRUE(before["estimates"]["points"][0]["thrust_N"].is_null());
  EXPECT_NE(before["estimates"]["message"].get<std::string>().find("geometry unknown"),
            std::string::npos);
  EXPECT_TRUE(before["rig"]["source"].is_null());
  // A replayed samara log describes its rig in log_info_t.
  samara::log_info_t info{};
  info.utime = run.EndUtime();
  info.rig_file_name = "sim_wing.toml";
  info.rig_file_toml = SimWingText();
  late.OnMessage("SAMARA_LOG_INFO", info, run.EndUtime() + 1'100'000);
  json after = State(late, run.EndUtime() + 1'200'000);
  json reference = State(early, run.EndUtime() + 1'200'000);
  EXPECT_EQ(after["rig"]["source"], "SAMARA_LOG_INFO");
  ASSERT_FALSE(after["estimates"]["C_T"].is_null()) << after["estimates"].dump();
  EXPECT_NEAR(after["estimates"]["C_T"]["value"].get<double>(),
              reference["estimates"]["C_T"]["value"].get<double>(), 1e-15);
  EXPECT_NEAR(after["estimates"]["C_Q"]["value"].get<double>(),
              reference["estimates"]["C_Q"]["value"].get<double>(), 1e-15);
  // A live session wins over a replayed log's header.
  late.OnMessage("SAMARA_SESSION", Session(SimWingText()), run.EndUtime() + 1'300'000);
  late.OnMessage("SAMARA_LOG_INFO", info, run.EndUtime() + 1'300'000);
  EXPECT_EQ(State(late, run.EndUtime() + 1'400'000)["rig"]["source"], "SAMARA_SESSION");
}

TEST(DashboardState, ANewConfigurationStartsItsOwnEstimates) {
  DashboardState s;
  s.OnMessage("SAMARA_SESSION", Session(SimWingText()), kT0);
  SyntheticRun run;
  for (const auto& e : run.Events()) testing::Feed(s, e);
  json j = State(s, run.EndUtime() + 1'000'000);
  ASSERT_EQ(j["estimates"]["config"], "w3_b20");
  // The next configuration of a campaign begins with its rest.
  samara::run_marker_t m{};
  m.utime = run.EndUtime() + 2'000'000;
  m.step = 0;
  m.kind = "wing";
  m.config = "w3_b30";
  m.phase = samara::run_marker_t::PHASE_REST;
  s.OnMessage("SAMARA_RUN_MARKER", m, m.utime);
  j = State(s, m.utime + 100000);
  EXPECT_EQ(j["config"], "w3_b30");
  EXPECT_TRUE(j["estimates"].is_null()) << j["estimates"].dump();
  ASSERT_EQ(j["campaign"].size(), 1u);
  EXPECT_EQ(j["campaign"][0]["config"], "w3_b20");
  EXPECT_FALSE(j["campaign"][0]["C_T"].is_null());
}

TEST(DashboardState, ABadRigFileIsReportedAndGivesNoThrust) {
  DashboardState s;
  s.OnMessage("SAMARA_SESSION", Session("[sim.load_cell]\narm_m = -1\n"), kT0);
  json j = State(s, kT0);
  EXPECT_TRUE(j["rig"]["geometry"].is_null());
  EXPECT_NE(j["rig"]["message"].get<std::string>().find("arm_m must be positive"),
            std::string::npos);
  s.OnMessage("SAMARA_SESSION", Session("[rig\nname = "), kT0);
  j = State(s, kT0);
  EXPECT_NE(j["rig"]["message"].get<std::string>().find("sim_wing.toml:1:"), std::string::npos)
      << j["rig"]["message"];
}

TEST(DashboardState, AWindowOfAnyLengthStaysWithinItsCapacity) {
  DashboardOptions o;
  o.max_window_samples = 1024;
  DashboardState s(o);
  s.OnMessage("SAMARA_SESSION", Session(SimWingText()), kT0);
  SyntheticRun run;
  run.omegas = {10.0, 20.0};
  run.measure_s = 30.0;
  run.ft_hz = 10000;  // 300 000 samples per window
  for (const auto& e : run.Events()) testing::Feed(s, e);
  json j = State(s, run.EndUtime() + 1'000'000);
  ASSERT_EQ(j["estimates"]["n_points"], 2);
  for (const json& p : j["estimates"]["points"]) {
    EXPECT_LE(p["n_ft"].get<int>(), 1024);
    EXPECT_GE(p["n_ft"].get<int>(), 512);
  }
  // Decimated evenly, the means stay those of the signal.
  const double w = j["estimates"]["points"][1]["omega_rad_per_s"].get<double>();
  EXPECT_NEAR(j["estimates"]["points"][1]["thrust_N"].get<double>(), testing::kTrueCT * w * w,
              2e-4);
}

TEST(DashboardState, WaitNewerAndClose) {
  DashboardState s;
  auto first = s.Update(kT0);
  EXPECT_EQ(s.WaitNewer(first->version, std::chrono::milliseconds(10)), nullptr);
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    s.Update(kT0 + 1);
  });
  auto next = s.WaitNewer(first->version, std::chrono::seconds(5));
  t.join();
  ASSERT_NE(next, nullptr);
  EXPECT_EQ(next->version, first->version + 1);
  std::thread c([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    s.Close();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(s.WaitNewer(next->version, std::chrono::seconds(30)), nullptr);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  c.join();
}

TEST(DashboardState, AClockThatJumpsBackRestartsThePlots) {
  DashboardState s;
  for (int k = 0; k < 100; ++k) s.OnMessage("SAMARA_FT", Ft(kT0 + k * 1000, k, 1.0), kT0);
  const int64_t earlier = kT0 - 3600'000'000LL;
  for (int k = 0; k < 2000; ++k) s.OnMessage("SAMARA_FT", Ft(earlier + k * 1000, k, 2.0), kT0);
  s.Update(kT0 + 1);
  json h = json::parse(*s.HistoryJson());
  ASSERT_FALSE(h["series"]["bin"].empty());
  EXPECT_LT(h["series"]["bin"].back().get<int64_t>(), kT0 / 50000 - 1000);
}

TEST(DashboardState, DeviceStatusIsShown) {
  DashboardState s;
  samara::device_status_t d{};
  d.utime = kT0;
  d.device = "load_cell";
  d.backend_uri = "sim://";
  d.lifecycle_state = 3;
  d.dropped = 7;
  d.last_fault = "no samples for 1 s";
  s.OnMessage("SAMARA_DEVICE_STATUS", d, kT0);
  json j = State(s, kT0 + 10);
  EXPECT_EQ(j["devices"]["load_cell"]["state"], "fault");
  EXPECT_EQ(j["devices"]["load_cell"]["dropped"], 7);
  EXPECT_EQ(j["devices"]["load_cell"]["last_fault"], "no samples for 1 s");
}

}  // namespace
}  // namespace samara::dashboard
