// The campaign runner in-process on the simulated bench: a short campaign
// of each kind runs to "complete" with the runs, markers and messages
// expected and nothing lost; each configuration flies its own wing and
// propeller load; the same plan and seed give bit-identical logs; a fault
// or a stop mid-campaign ends safe with every log readable, and --resume
// completes the campaign without touching what was recorded.
#include "drivers/runtime/campaign_runner.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <thread>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "drivers/runtime/log_recorder.h"
#include "lcmtypes/channels.h"
#include "lib/campaign/plan.h"
#include "lib/common/file_io.h"
#include "lib/logio/event_log.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"
#include "samara/force_torque_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/emulators/gpd3303/gpd3303_emulator.h"

namespace samara::runtime {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("campaign_runner_test_" + name);
  fs::remove_all(d);
  return d.string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A simulated bench with every device, as fast as possible.
std::string RigText(const std::string& payload, const std::string& device_extra = "",
                    uint64_t seed = 11) {
  return R"([rig]
name = "test_rig"
[limits]
max_turntable_rate_rad_per_s = 40.0
max_turntable_accel_rad_per_s2 = 20.0
max_supply_voltage_V = 3.2
max_supply_current_A = 3.0
command_timeout_s = 0.5
[devices.load_cell]
kind = "force_torque"
uri = "sim://"
rate_Hz = 1000
sensor_timeout_s = 0.5
)" + device_extra +
         R"(
[devices.turntable]
kind = "turntable"
uri = "sim://"
[devices.supply]
kind = "supply"
uri = "sim://"
[devices.power]
kind = "power"
uri = "sim://"
[devices.tach]
kind = "tachometer"
uri = "sim://"
rate_Hz = 10
[sim]
payload = ")" +
         payload + R"("
seed = )" +
         std::to_string(seed) + R"(
time_scale = 0
[sim.wing]
r_m = [0.03, 0.30]
chord_m = [0.05, 0.05]
beta_deg = 45
[sim.motor]
count = 1
)";
}

RigFile Rig(const std::string& text) {
  Result<RigFile> r = ParseRigFile(text, "rig.toml");
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

campaign::Plan Plan(const std::string& text) {
  Result<campaign::Plan> p = campaign::ParsePlan(text, "plan.toml", "");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return *p;
}

const char kWingPlan[] = R"([campaign]
name = "wings"
[geometry.wa]
r_m = [0.03, 0.10, 0.20]
chord_m = [0.04, 0.08, 0.05]
[geometry.wb]
r_m = [0.02, 0.25]
chord_m = [0.03, 0.03]
[defaults]
kind = "wing"
rest_s = 1.0
settle_s = 2.0
measure_s = 4.0
rates_rad_per_s = [15.708, 31.416]
[[configs]]
wing = "wa"
beta_deg = [10, 30]
[[configs]]
wing = "wb"
beta_deg = 20
)";

const char kTarePlan[] = R"([campaign]
name = "tare"
[[configs]]
kind = "tare"
rest_s = 1.0
settle_s = 2.0
measure_s = 3.0
repeats = 2
rates_rad_per_s = [10.0, 20.0, 30.0]
)";

const char kMotorPlan[] = R"([campaign]
name = "motor"
[[configs]]
kind = "motor"
loads = ["half", "full"]
rest_s = 1.0
settle_s = 2.0
measure_s = 5.0
voltages_V = [1.5, 3.0]
[sim.loads.half]
c1 = 3.115e-8
c2 = 0.535
c3 = 1.16e-10
kappa_p = 1.2
r_p = 0.02
[sim.loads.full]
c1 = 6.23e-8
c2 = 0.535
c3 = 2.32e-10
kappa_p = 1.2
r_p = 0.02
)";

const char kPropPlan[] = R"([campaign]
name = "prop"
r_m = 0.247
[defaults]
rest_s = 1.0
settle_s = 2.0
measure_s = 3.0
[[configs]]
kind = "tare"
rates_rad_per_s = [10.0, 20.0]
[[configs]]
kind = "prop"
config = "static"
voltages_V = [1.0, 2.0]
[[configs]]
kind = "prop"
config = "u194"
voltage_V = 1.94
free_stream_m_per_s = [2.0, 5.0]
)";

// Answers every prompt and records them; optionally stops the campaign.
class TestConsole final : public CampaignConsole {
 public:
  std::vector<std::string> prompts;
  std::atomic<bool>* stop = nullptr;
  std::atomic<int>* stop_signal = nullptr;
  int stop_in_run = 0;      // 1-based run whose first MEASURE asks the stop
  int stop_before_run = 0;  // 1-based run whose start asks the stop
  int ticks = 0;
  double last_eta = -1.0;
  bool Prompt(const campaign::PlannedRun& run, const std::string& text, int, int,
              const std::atomic<bool>*) override {
    prompts.push_back(run.config + ": " + text);
    return true;
  }
  void OnMarker(const CampaignProgress& p, const samara::run_marker_t& m) override {
    if (stop != nullptr && p.run == stop_in_run && m.phase == samara::run_marker_t::PHASE_MEASURE) {
      stop_signal->store(SIGINT);
      stop->store(true);
    }
  }
  void OnRunStart(const CampaignProgress& p) override {
    if (stop != nullptr && p.run == stop_before_run) {
      stop_signal->store(SIGTERM);
      stop->store(true);
    }
  }
  void OnTick(const CampaignProgress& p) override {
    ++ticks;
    last_eta = p.eta_wall_s;
  }
};

struct Outcome {
  Status create;
  Status run;
  CampaignSummary summary;
  std::vector<std::string> prompts;
  int ticks = 0;
};

Outcome RunCampaign(const std::string& plan, const std::string& rig, const std::string& dir,
                    CampaignOptions o = {}, TestConsole* console = nullptr,
                    std::atomic<bool>* stop = nullptr, std::atomic<int>* sig = nullptr) {
  Outcome out;
  o.out_dir = dir;
  TestConsole local;
  if (console == nullptr) console = &local;
  Result<std::unique_ptr<CampaignRunner>> c =
      CampaignRunner::Create(Plan(plan), Rig(rig), BackendRegistry::Default(), o);
  out.create = c.status();
  if (!c.ok()) return out;
  std::atomic<bool> no_stop{false};
  std::atomic<int> no_sig{0};
  out.run = (*c)->Run(console, stop != nullptr ? stop : &no_stop, sig != nullptr ? sig : &no_sig);
  out.summary = (*c)->summary();
  out.prompts = console->prompts;
  out.ticks = console->ticks;
  return out;
}

// What a log holds, decoded.
struct LogView {
  logio::ReadStats read;
  std::map<std::string, uint64_t> count;
  uint64_t events = 0;
  std::vector<samara::run_marker_t> markers;
  std::vector<samara::session_info_t> sessions;
  std::string first_channel;
  std::vector<samara::force_torque_t> ft;
  std::vector<samara::turntable_state_t> turntable;
  std::vector<samara::supply_state_t> supply;
  std::vector<samara::tachometer_t> tach;
};

template <typename Msg>
bool Decode(const logio::LogEvent& e, Msg* m) {
  return m->decode(e.data.data(), 0, static_cast<int>(e.data.size())) >= 0;
}

LogView ReadLog(const std::string& path) {
  LogView v;
  Result<std::unique_ptr<logio::EventLogReader>> r = logio::EventLogReader::Open(path);
  EXPECT_TRUE(r.ok()) << path;
  if (!r.ok()) return v;
  logio::LogEvent e;
  for (;;) {
    Result<bool> more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    if (v.events++ == 0) v.first_channel = e.channel;
    ++v.count[e.channel];
    if (e.channel == channels::kRunMarker) {
      samara::run_marker_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.markers.push_back(m);
    } else if (e.channel == channels::kSession) {
      samara::session_info_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.sessions.push_back(m);
    } else if (e.channel == channels::kForceTorque) {
      samara::force_torque_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.ft.push_back(m);
    } else if (e.channel == channels::kTurntableState) {
      samara::turntable_state_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.turntable.push_back(m);
    } else if (e.channel == channels::kSupplyState) {
      samara::supply_state_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.supply.push_back(m);
    } else if (e.channel == channels::kTachometer) {
      samara::tachometer_t m;
      EXPECT_TRUE(Decode(e, &m));
      v.tach.push_back(m);
    }
  }
  v.read = (*r)->stats();
  return v;
}

nlohmann::json CampaignJsonOf(const std::string& dir) {
  return nlohmann::json::parse(ReadText((fs::path(dir) / kCampaignJson).string()));
}

// Every complete run's log: session first, the schedule's markers in order,
// one session for all, the resolved plan inside, as many events as counted.
void ExpectCompleteCampaign(const Outcome& o, const std::string& dir, const campaign::Plan& plan) {
  ASSERT_TRUE(o.create.ok()) << o.create.ToString();
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  EXPECT_EQ(o.summary.status, "complete") << o.summary.message;
  ASSERT_EQ(o.summary.runs.size(), plan.runs.size());
  const nlohmann::json j = CampaignJsonOf(dir);
  EXPECT_EQ(j["status"], "complete");
  EXPECT_EQ(j["in_progress"], false);
  EXPECT_GT(j["rig_time_s"].get<double>(), 0.0);
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  ASSERT_EQ(j["runs"].size(), plan.runs.size());
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const campaign::PlannedRun& p = plan.runs[i];
    const nlohmann::json& r = j["runs"][i];
    for (const char* key : {"config", "wing", "beta_deg", "kind", "log", "messages", "lost"}) {
      EXPECT_TRUE(r.contains(key)) << key;
    }
    EXPECT_EQ(r["config"], p.config);
    EXPECT_EQ(r["kind"], p.kind);
    EXPECT_EQ(r["status"], "complete");
    EXPECT_EQ(r["lost"], 0);
    EXPECT_EQ(r["log"], fmt::format("{:03d}_{}.lcm", i + 1, p.config));
    LogView v = ReadLog((fs::path(dir) / r["log"].get<std::string>()).string());
    EXPECT_EQ(v.read.corrupt_events, 0u);
    EXPECT_FALSE(v.read.truncated_tail);
    EXPECT_EQ(v.events, r["messages"].get<uint64_t>()) << p.config;
    EXPECT_EQ(v.first_channel, channels::kSession);
    ASSERT_FALSE(v.sessions.empty());
    for (const samara::session_info_t& s : v.sessions) {
      EXPECT_EQ(s.session_id, o.summary.session_id);
      EXPECT_EQ(s.command, "run");
      EXPECT_EQ(s.plan_toml, plan.resolved_toml);
      EXPECT_EQ(s.plan_file_name, "plan.toml");
      EXPECT_EQ(s.rig_name, "test_rig");
      EXPECT_NE(s.rig_file_toml.find("[devices.load_cell]"), std::string::npos);
      EXPECT_NE(s.software_version.find("samara-bench"), std::string::npos);
    }
    // REST, (SETTLE, MEASURE) × steps, [spin-down SETTLE], REST, DONE.
    const int steps = static_cast<int>(p.steps.size()) * p.repeats;
    ASSERT_GE(v.markers.size(), static_cast<size_t>(2 * steps + 3));
    EXPECT_EQ(v.markers.front().phase, +samara::run_marker_t::PHASE_REST);
    EXPECT_EQ(v.markers.front().step, -1);
    EXPECT_EQ(v.markers.back().phase, +samara::run_marker_t::PHASE_DONE);
    int measures = 0;
    for (const samara::run_marker_t& m : v.markers) {
      EXPECT_EQ(m.session_id, o.summary.session_id);
      EXPECT_EQ(m.kind, p.kind);
      EXPECT_EQ(m.config, p.config);
      EXPECT_EQ(m.planned_steps, steps);
      if (m.phase == samara::run_marker_t::PHASE_MEASURE) {
        const campaign::PlanStep& s = p.steps[measures % p.steps.size()];
        EXPECT_EQ(m.setpoint_rate_rad_per_s, s.rate_rad_per_s);
        // Settled from the data (the plans' default), after at least
        // settle_s, within the timeout: the marker says so, and how long.
        if (p.settle.detect) {
          EXPECT_EQ(m.settled, +samara::run_marker_t::SETTLED_YES)
              << p.config << " step " << m.step;
          EXPECT_GE(m.settle_time_s, s.settle_s - 1e-9);
          EXPECT_LT(m.settle_time_s, p.settle.timeout_s);
        } else {
          EXPECT_EQ(m.settled, +samara::run_marker_t::SETTLED_FIXED);
          EXPECT_DOUBLE_EQ(m.settle_time_s, s.settle_s);
        }
        ++measures;
      }
    }
    EXPECT_EQ(measures, steps);
    // Each MEASURE marker travels with a session message right before it.
    EXPECT_GE(v.count[channels::kSession], v.markers.size());
    EXPECT_GT(v.count[channels::kForceTorque], 0u);
  }
}

TEST(CampaignRunner, WingCampaignFliesEachConfigurationsOwnWing) {
  const std::string dir = TempDir("wing");
  const campaign::Plan plan = Plan(kWingPlan);
  Outcome o = RunCampaign(kWingPlan, RigText("wing"), dir);
  ExpectCompleteCampaign(o, dir, plan);
  EXPECT_EQ(o.prompts,
            (std::vector<std::string>{"wa_b10: Mount wing wa and set the pitch jig to 10°",
                                      "wa_b30: Set the pitch jig to 30° (wing wa)",
                                      "wb_b20: Mount wing wb and set the pitch jig to 20°"}));
  EXPECT_GT(o.ticks, 1000);
  // C_T from the thrust moment of the last MEASURE window against the
  // model of the run's own wing at its pitch (not the rig's [sim.wing]).
  const models::LiftDragCoefficients<double> k{0.10, 1.70, 0.0437, 1.106};
  std::vector<double> measured;
  for (const campaign::PlannedRun& p : plan.runs) {
    const campaign::WingStations& w = *plan.Wing(p.wing);
    Result<models::WingGeometry> g = models::WingGeometry::FromStations(w.wing, w.r_m, w.chord_m);
    ASSERT_TRUE(g.ok());
    Result<models::WingCoefficients<double>> c =
        models::PredictWingCoefficients(*g, k, p.beta_deg * std::numbers::pi / 180.0, 1.204);
    ASSERT_TRUE(c.ok());
    LogView v =
        ReadLog((fs::path(dir) / fmt::format("{:03d}_{}.lcm", p.index + 1, p.config)).string());
    int64_t from = 0, to = 0;
    for (size_t i = 0; i + 1 < v.markers.size(); ++i) {
      if (v.markers[i].phase == samara::run_marker_t::PHASE_MEASURE) {
        from = v.markers[i].utime;
        to = v.markers[i + 1].utime;
      }
    }
    double sum = 0.0;
    int n = 0;
    for (const samara::force_torque_t& f : v.ft) {
      if (f.utime >= from && f.utime < to) {
        sum += f.torque[0] / 0.150;
        ++n;
      }
    }
    ASSERT_GT(n, 3000);
    const double omega = 31.416;
    const double c_t = sum / n / (omega * omega);
    EXPECT_NEAR(c_t, c->C_T, 0.02 * c->C_T) << p.config;
    measured.push_back(c_t);
  }
  EXPECT_GT(std::abs(measured[1] - measured[0]), 0.2 * measured[0]);  // the pitch changed
}

// Counts what an extra in-process consumer (a dashboard) is handed.
struct CountingSink final : MessageSink {
  uint64_t messages = 0;
  std::map<std::string, uint64_t> by_channel;
  void Write(const std::string& channel, int64_t, const uint8_t*, size_t) override {
    ++messages;
    ++by_channel[channel];
  }
};

TEST(CampaignRunner, TareCampaign) {
  const std::string dir = TempDir("tare");
  CountingSink sink;
  CampaignOptions o;
  o.sinks = {&sink};
  Outcome out = RunCampaign(kTarePlan, RigText("prop"), dir, o);
  ExpectCompleteCampaign(out, dir, Plan(kTarePlan));
  EXPECT_EQ(
      out.prompts,
      (std::vector<std::string>{"tare: Remove the propellers: the platform spins alone (tare)"}));
  // Every message of the log went to the extra sink too.
  EXPECT_EQ(sink.messages, out.summary.runs.at(0).messages);
  EXPECT_EQ(sink.by_channel[channels::kForceTorque],
            ReadLog(dir + "/001_tare.lcm").count[channels::kForceTorque]);
}

TEST(CampaignRunner, MotorSweepSwapsThePropellerLoad) {
  const std::string dir = TempDir("motor");
  const campaign::Plan plan = Plan(kMotorPlan);
  Outcome o = RunCampaign(kMotorPlan, RigText("prop"), dir);
  ExpectCompleteCampaign(o, dir, plan);
  ASSERT_EQ(o.prompts.size(), 2u);
  EXPECT_EQ(o.prompts[1],
            "motor_full: Fit propeller load full on the motor and aim the tachometer at it");
  // The speed at 3.0 V is the steady state of the run's own load.
  std::vector<double> omega;
  for (const campaign::PlannedRun& p : plan.runs) {
    const campaign::SimLoad& l = plan.sim_loads.at(p.load);
    Result<models::MotorPropellerState<double>> want = models::SolveMotorPropeller(
        models::MotorConstants{6.58e-4, 0.87},
        models::PropellerCoefficients<double>{l.c1, l.c2, l.c3, l.kappa_p},
        models::PropellerSpec{l.r_p, 1.204}, 3.0, 0.0);
    ASSERT_TRUE(want.ok());
    LogView v =
        ReadLog((fs::path(dir) / fmt::format("{:03d}_{}.lcm", p.index + 1, p.config)).string());
    int64_t from = 0, to = 0;
    for (size_t i = 0; i + 1 < v.markers.size(); ++i) {
      if (v.markers[i].phase == samara::run_marker_t::PHASE_MEASURE) {
        from = v.markers[i].utime;
        to = v.markers[i + 1].utime;
      }
    }
    double sum = 0.0;
    int n = 0;
    for (const samara::tachometer_t& t : v.tach) {
      if (t.utime >= from && t.utime < to) {
        sum += t.omega_rad_per_s;
        ++n;
      }
    }
    ASSERT_GE(n, 40);
    EXPECT_NEAR(sum / n, want->omega_rad_per_s, 15.0) << p.config;
    omega.push_back(want->omega_rad_per_s);
  }
  EXPECT_GT(omega[0] - omega[1], 100.0);  // the lighter load spins faster
}

TEST(CampaignRunner, PropCampaign) {
  const std::string dir = TempDir("prop");
  Outcome o = RunCampaign(kPropPlan, RigText("prop"), dir);
  ExpectCompleteCampaign(o, dir, Plan(kPropPlan));
  EXPECT_EQ(o.prompts.size(), 2u);  // remove the propellers; fit them (once for both prop runs)
}

TEST(CampaignRunner, SamePlanAndSeedGiveBitIdenticalLogs) {
  const std::string a = TempDir("det_a"), b = TempDir("det_b"), c = TempDir("det_c");
  ASSERT_EQ(RunCampaign(kPropPlan, RigText("prop"), a).summary.status, "complete");
  ASSERT_EQ(RunCampaign(kPropPlan, RigText("prop"), b).summary.status, "complete");
  ASSERT_EQ(RunCampaign(kPropPlan, RigText("prop", "", 12), c).summary.status, "complete");
  for (const char* log : {"001_tare.lcm", "002_static.lcm", "003_u194.lcm"}) {
    const std::string x = ReadText((fs::path(a) / log).string());
    EXPECT_GT(x.size(), 100000u);
    EXPECT_TRUE(x == ReadText((fs::path(b) / log).string())) << log;
    EXPECT_FALSE(x == ReadText((fs::path(c) / log).string()))
        << log << ": another seed, the same log";
  }
  // Each run draws its own noise: two runs of a campaign never share a seed.
  const nlohmann::json j = CampaignJsonOf(a);
  EXPECT_NE(j["runs"][0]["seed"], j["runs"][1]["seed"]);
}

// With fault_stop_after_reads = 1200 the load cell stops answering 12 s
// into the second run (one read per 10 ms tick; a new device every run);
// the first run (9.5 s) completes, the second (19.5 s) does not.
const char kFaultPlan[] = R"([campaign]
name = "fault"
[settle]
mode = "fixed"    # the fault thresholds count on the runs' lengths
[defaults]
rest_s = 1.0
settle_s = 2.0
measure_s = 3.0
[[configs]]
kind = "tare"
rates_rad_per_s = [10.0]
[[configs]]
kind = "prop"
config = "spin"
rate_rad_per_s = 10.0
voltages_V = [1.0, 2.0, 2.5]
[[configs]]
kind = "prop"
config = "last"
voltages_V = [1.0]
)";

void ExpectEndedSafe(const LogView& v) {
  ASSERT_FALSE(v.turntable.empty());
  ASSERT_FALSE(v.supply.empty());
  EXPECT_EQ(v.turntable.back().commanded_rate_rad_per_s, 0.0);
  EXPECT_LT(std::abs(v.turntable.back().rate_rad_per_s), 0.1);
  for (size_t i = v.supply.size() - 2; i < v.supply.size(); ++i) {
    EXPECT_FALSE(v.supply[i].output_on) << "channel " << v.supply[i].channel;
  }
}

TEST(CampaignRunner, FaultEndsSafeThenResumeCompletes) {
  const std::string dir = TempDir("fault");
  const std::string faulty = RigText("prop", "fault_stop_after_reads = 1200\n");
  Outcome o = RunCampaign(kFaultPlan, faulty, dir);
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  EXPECT_EQ(o.summary.status, "fault");
  ASSERT_EQ(o.summary.runs.size(), 2u);
  EXPECT_EQ(o.summary.runs[0].status, "complete");
  EXPECT_EQ(o.summary.runs[1].status, "fault");
  ASSERT_FALSE(o.summary.runs[1].faults.empty());
  EXPECT_NE(o.summary.runs[1].faults[0].find("load_cell"), std::string::npos)
      << o.summary.runs[1].faults[0];
  nlohmann::json j = CampaignJsonOf(dir);
  EXPECT_EQ(j["status"], "fault");
  EXPECT_EQ(j["in_progress"], false);
  const std::string first_log = ReadText(dir + "/001_tare.lcm");
  const std::string partial = ReadText(dir + "/002_spin.lcm");
  LogView v = ReadLog(dir + "/002_spin.lcm");
  EXPECT_EQ(v.read.corrupt_events, 0u);
  EXPECT_FALSE(v.read.truncated_tail);
  EXPECT_EQ(v.events, j["runs"][1]["messages"].get<uint64_t>());
  EXPECT_NE(v.markers.back().phase,
            +samara::run_marker_t::PHASE_DONE);  // no DONE for a faulted schedule
  ExpectEndedSafe(v);
  // The supply was on when the fault came.
  bool was_on = false;
  for (const samara::supply_state_t& s : v.supply) was_on = was_on || s.output_on;
  EXPECT_TRUE(was_on);

  // Resume with the rig repaired: the complete run is skipped, the partial
  // log is kept and the run is made again under a new name.
  CampaignOptions resume;
  resume.resume = true;
  TestConsole console;
  Outcome r = RunCampaign(kFaultPlan, RigText("prop"), dir, resume, &console);
  ASSERT_TRUE(r.create.ok()) << r.create.ToString();
  EXPECT_EQ(r.summary.status, "complete") << r.summary.message;
  EXPECT_EQ(r.summary.skipped_runs, 1);
  ASSERT_EQ(r.summary.runs.size(), 4u);  // history: tare, spin (fault), spin (retry), last
  EXPECT_EQ(r.summary.runs[2].log, "002_spin.retry1.lcm");
  EXPECT_EQ(r.summary.runs[2].attempt, 2);
  EXPECT_EQ(r.summary.runs[2].status, "complete");
  EXPECT_EQ(r.summary.runs[3].log, "003_last.lcm");
  EXPECT_EQ(r.summary.session_id, o.summary.session_id);  // one session for the campaign
  EXPECT_EQ(ReadText(dir + "/001_tare.lcm"), first_log);
  EXPECT_EQ(ReadText(dir + "/002_spin.lcm"), partial);
  // The bench's state is unknown after a resume: the whole set-up is asked.
  ASSERT_FALSE(console.prompts.empty());
  EXPECT_EQ(console.prompts[0], "spin: Fit the propellers on the platform");
  j = CampaignJsonOf(dir);
  EXPECT_EQ(j["status"], "complete");
  EXPECT_GT(j["rig_time_s"].get<double>(), o.summary.rig_time_s);
  // The re-made run is the run an uninterrupted campaign makes.
  const std::string clean = TempDir("fault_clean");
  ASSERT_EQ(RunCampaign(kFaultPlan, RigText("prop"), clean).summary.status, "complete");
  EXPECT_TRUE(ReadText(dir + "/002_spin.retry1.lcm") == ReadText(clean + "/002_spin.lcm"));
}

TEST(CampaignRunner, TurntableFaultEndsSafe) {
  const std::string dir = TempDir("turntable_fault");
  // The turntable's feedback stops 12 s into the second run (50 reads/s).
  std::string rig = RigText("prop");
  const std::string table = "[devices.turntable]\nkind = \"turntable\"\nuri = \"sim://\"\n";
  rig.replace(rig.find(table), table.size(), table + "fault_stop_after_reads = 600\n");
  Outcome o = RunCampaign(kFaultPlan, rig, dir);
  ASSERT_TRUE(o.run.ok());
  EXPECT_EQ(o.summary.status, "fault");
  ASSERT_EQ(o.summary.runs.size(), 2u);
  EXPECT_EQ(o.summary.runs[1].status, "fault");
  LogView v = ReadLog(dir + "/002_spin.lcm");
  EXPECT_EQ(v.read.corrupt_events, 0u);
  ASSERT_GE(v.supply.size(), 2u);
  EXPECT_FALSE(v.supply.back().output_on);
  EXPECT_FALSE(v.supply[v.supply.size() - 2].output_on);
}

TEST(CampaignRunner, TripEndsTheRunAsAFaultInCampaignJson) {
  const std::string dir = TempDir("trip");
  // The supply reads 3.5 A from 4 s into any run with its output on: the
  // tare spin (supply off) completes, the powered run trips.
  std::string rig = RigText("prop") + "[trips]\nsupply_current_A = 2.9\n";
  const std::string table = "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\n";
  rig.replace(rig.find(table), table.size(), table + "fault_at_s = 4.0\nfault_current_A = 3.5\n");
  Outcome o = RunCampaign(kFaultPlan, rig, dir);
  ASSERT_TRUE(o.create.ok()) << o.create.ToString();
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  EXPECT_EQ(o.summary.status, "fault");
  ASSERT_EQ(o.summary.runs.size(), 2u);
  EXPECT_EQ(o.summary.runs[0].status, "complete");
  EXPECT_EQ(o.summary.runs[1].status, "fault");
  EXPECT_EQ(o.summary.runs[1].end_reason, "device fault");
  ASSERT_FALSE(o.summary.runs[1].faults.empty());
  EXPECT_EQ(o.summary.runs[1].faults[0],
            "supply: trip: channel 1 current 3.500 A is beyond trips.supply_current_A = 2.9 A");
  // Found at 4 s, not at the end of the 17 s schedule (the safe stop's
  // ramp and settling follow).
  EXPECT_LT(o.summary.runs[1].rig_time_s, 7.0);
  const nlohmann::json j = CampaignJsonOf(dir);
  EXPECT_EQ(j["status"], "fault");
  EXPECT_EQ(j["runs"][1]["status"], "fault");
}

TEST(CampaignRunner, LimitBeyondTheSupplyIsRefusedBeforeTheFirstRun) {
  const std::string dir = TempDir("beyond");
  std::string rig = RigText("prop");
  rig.replace(rig.find("max_supply_current_A = 3.0"), 26, "max_supply_current_A = 4.5");
  Outcome o = RunCampaign(kFaultPlan, rig, dir);
  ASSERT_FALSE(o.create.ok());
  EXPECT_NE(o.create.message().find(
                "max_supply_current_A = 4.5 A is beyond the instrument's 0–3.2 A range on "
                "channel 1"),
            std::string::npos)
      << o.create.message();
  EXPECT_FALSE(fs::exists(fs::path(dir) / "001_tare.lcm"));
}

TEST(CampaignRunner, PlanBeyondTheGpdIsRefusedAtTheFirstRunBeforeAnythingMoves) {
  auto emu = emulators::Gpd3303Emulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  const std::string dir = TempDir("refused");
  std::string rig = RigText("prop");
  rig.replace(rig.find("max_supply_current_A = 3.0"), 26, "max_supply_current_A = 4.5");
  const std::string table = "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\n";
  rig.replace(rig.find(table), table.size(),
              "[devices.supply]\nkind = \"supply\"\nuri = \"gpd3303://" + (*emu)->path() + "\"\n");
  Outcome o = RunCampaign(kFaultPlan, rig, dir);
  ASSERT_TRUE(o.create.ok()) << o.create.ToString();  // the range is read from the unit
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  EXPECT_EQ(o.summary.status, "refused");
  EXPECT_TRUE(o.summary.preflight_refused);
  ASSERT_EQ(o.summary.runs.size(), 1u);
  EXPECT_EQ(o.summary.runs[0].status, "refused");
  EXPECT_NE(o.summary.message.find(
                "max_supply_current_A = 4.5 A is beyond the instrument's 0–3.2 A range on "
                "channel 1; nothing was moved"),
            std::string::npos)
      << o.summary.message;
  EXPECT_FALSE((*emu)->output_on());
  EXPECT_EQ(CampaignJsonOf(dir)["status"], "refused");
}

// A run refused after its devices were configured recorded the session
// already; under --force that must not take the place of a complete log.
TEST(CampaignRunner, ARefusedRunNeverReplacesAnEarlierLogUnderForce) {
  const std::string dir = TempDir("refused_keeps_earlier");
  ASSERT_EQ(RunCampaign(kFaultPlan, RigText("prop"), dir).summary.status, "complete");
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".lcm") logs.push_back(e.path().string());
  ASSERT_FALSE(logs.empty());
  std::map<std::string, std::string> earlier;
  for (const std::string& p : logs) earlier[p] = ReadText(p);

  auto emu = emulators::Gpd3303Emulator::Start();
  ASSERT_TRUE(emu.ok()) << emu.status().ToString();
  std::string rig = RigText("prop");
  rig.replace(rig.find("max_supply_current_A = 3.0"), 26, "max_supply_current_A = 4.5");
  const std::string table = "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\n";
  rig.replace(rig.find(table), table.size(),
              "[devices.supply]\nkind = \"supply\"\nuri = \"gpd3303://" + (*emu)->path() + "\"\n");
  CampaignOptions force;
  force.force = true;
  Outcome o = RunCampaign(kFaultPlan, rig, dir, force);
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  ASSERT_EQ(o.summary.status, "refused");
  for (const auto& [path, bytes] : earlier) EXPECT_EQ(ReadText(path), bytes) << path;
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(CampaignRunner, StopMidCampaignEndsAbortedAndSafe) {
  const std::string dir = TempDir("stop");
  std::atomic<bool> stop{false};
  std::atomic<int> sig{0};
  TestConsole console;
  console.stop = &stop;
  console.stop_signal = &sig;
  console.stop_in_run = 2;
  Outcome o = RunCampaign(kFaultPlan, RigText("prop"), dir, {}, &console, &stop, &sig);
  ASSERT_TRUE(o.run.ok());
  EXPECT_EQ(o.summary.status, "aborted");
  EXPECT_EQ(o.summary.stop_signal, SIGINT);
  ASSERT_EQ(o.summary.runs.size(), 2u);
  EXPECT_EQ(o.summary.runs[1].status, "aborted");
  EXPECT_EQ(CampaignJsonOf(dir)["status"], "aborted");
  LogView v = ReadLog(dir + "/002_spin.lcm");
  EXPECT_EQ(v.read.corrupt_events, 0u);
  EXPECT_FALSE(v.read.truncated_tail);
  ExpectEndedSafe(v);
  // And --resume completes it.
  CampaignOptions resume;
  resume.resume = true;
  EXPECT_EQ(RunCampaign(kFaultPlan, RigText("prop"), dir, resume).summary.status, "complete");
}

// The generic stop hook (`samara run --until-se` uses it): called between
// runs with the run just complete, never after the last; a reason ends the
// campaign "complete" there, the later runs not started, and campaign.json
// carries the reason and the hooks' extra keys.
TEST(CampaignRunner, StopHookEndsTheCampaignCompleteBetweenRuns) {
  for (int stop_after : {1, 3}) {
    const std::string dir = TempDir(fmt::format("stophook{}", stop_after));
    CampaignOptions o;
    o.out_dir = dir;
    auto c = CampaignRunner::Create(Plan(kFaultPlan), Rig(RigText("prop")),
                                    BackendRegistry::Default(), o);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    std::vector<int> asked;
    (*c)->on_run_complete = [&](const RunRecord& r) {
      (*c)->extra_json["hook"] = fmt::format("{{\"after_run\": {}}}", r.index + 1);
    };
    (*c)->stop_after_run = [&](const RunRecord& r) -> std::optional<std::string> {
      asked.push_back(r.index + 1);
      if (r.index + 1 == stop_after) return std::string("enough data");
      return std::nullopt;
    };
    TestConsole console;
    std::atomic<bool> no_stop{false};
    ASSERT_TRUE((*c)->Run(&console, &no_stop).ok());
    const CampaignSummary& sum = (*c)->summary();
    const nlohmann::json j = CampaignJsonOf(dir);
    EXPECT_EQ(sum.status, "complete");
    EXPECT_EQ(j["status"], "complete");
    EXPECT_EQ(j["in_progress"], false);
    if (stop_after == 1) {
      EXPECT_EQ(asked, std::vector<int>{1});
      EXPECT_EQ(sum.stop_reason, "enough data");
      EXPECT_EQ(sum.runs_not_started, 2);
      EXPECT_EQ(sum.message, "enough data; 2 of 3 runs not started");
      EXPECT_EQ(j["stop_reason"], "enough data");
      EXPECT_EQ(j["runs_not_started"], 2);
      ASSERT_EQ(sum.runs.size(), 1u);
      EXPECT_FALSE(fs::exists(dir + "/002_spin.lcm"));
      EXPECT_EQ(j["hook"]["after_run"], 1);
      ExpectEndedSafe(ReadLog(dir + "/001_tare.lcm"));
    } else {
      // A reason after the last run has nothing to stop: never asked.
      EXPECT_EQ(asked, (std::vector<int>{1, 2}));
      EXPECT_TRUE(sum.stop_reason.empty());
      EXPECT_FALSE(j.contains("stop_reason"));
      EXPECT_EQ(sum.message, "3 of 3 runs complete");
      EXPECT_EQ(sum.runs.size(), 3u);
      EXPECT_EQ(j["hook"]["after_run"], 3);
    }
  }
}

TEST(CampaignRunner, FixedSettlingLastsSettleS) {
  const std::string plan = std::string(kTarePlan).replace(
      std::string(kTarePlan).find("[[configs]]"), 11, "[settle]\nmode = \"fixed\"\n[[configs]]");
  const std::string dir = TempDir("fixed");
  Outcome o = RunCampaign(plan, RigText("prop"), dir);
  ExpectCompleteCampaign(o, dir, Plan(plan));  // SETTLED_FIXED, settle_time_s = settle_s
  // 1 + 2 × 3 × (2 + 3) + 1 s and the spin-down from 30 rad/s (1.5 + 2 s).
  EXPECT_NEAR(o.summary.runs[0].rig_time_s, 35.5, 0.02);
}

TEST(CampaignRunner, ASettleThatNeverComesTimesOutAndMarksTheWindowUnsettled) {
  // Zero tolerances: the noise alone keeps every step from settling.
  const std::string plan = R"([campaign]
name = "never"
[settle]
timeout_s = 4.0
load_window_s = 1.0
rate_tolerance_rad_per_s = 0
rate_tolerance_fraction = 0
load_drift_fraction = 0
load_drift_sigmas = 0
[[configs]]
kind = "tare"
rest_s = 1.0
settle_s = 2.0
measure_s = 2.0
rates_rad_per_s = [10.0, 20.0]
)";
  const std::string dir = TempDir("never");
  Outcome o = RunCampaign(plan, RigText("prop"), dir);
  ASSERT_TRUE(o.run.ok());
  EXPECT_EQ(o.summary.status, "complete");  // unsettled windows are data, flagged
  ASSERT_EQ(o.summary.runs.size(), 1u);
  EXPECT_EQ(o.summary.runs[0].steps_unsettled, 2);
  EXPECT_EQ(CampaignJsonOf(dir)["runs"][0]["steps_unsettled"], 2);
  LogView v = ReadLog(dir + "/001_tare.lcm");
  int unsettled = 0;
  for (const samara::run_marker_t& m : v.markers) {
    if (m.phase == samara::run_marker_t::PHASE_SETTLE && m.step >= 0 && m.step < 2) {
      EXPECT_DOUBLE_EQ(m.planned_duration_s, 4.0);  // open-ended: at most the timeout
    }
    if (m.phase != samara::run_marker_t::PHASE_MEASURE) continue;
    EXPECT_EQ(m.settled, +samara::run_marker_t::SETTLED_TIMED_OUT);
    EXPECT_DOUBLE_EQ(m.settle_time_s, 4.0);
    ++unsettled;
  }
  EXPECT_EQ(unsettled, 2);
}

TEST(CampaignRunner, StopBeforeARunStartsLeavesNoTraceOfIt) {
  const std::string dir = TempDir("stop_before");
  std::atomic<bool> stop{false};
  std::atomic<int> sig{0};
  TestConsole console;
  console.stop = &stop;
  console.stop_signal = &sig;
  console.stop_before_run = 2;
  Outcome o = RunCampaign(kFaultPlan, RigText("prop"), dir, {}, &console, &stop, &sig);
  ASSERT_TRUE(o.run.ok());
  EXPECT_EQ(o.summary.status, "aborted");
  EXPECT_EQ(o.summary.stop_signal, SIGTERM);
  ASSERT_EQ(o.summary.runs.size(), 1u);  // nothing ran in run 2: no record, no log
  EXPECT_FALSE(fs::exists(dir + "/002_spin.lcm"));
  EXPECT_EQ(CampaignJsonOf(dir)["runs"].size(), 1u);
  CampaignOptions resume;
  resume.resume = true;
  Outcome r = RunCampaign(kFaultPlan, RigText("prop"), dir, resume);
  EXPECT_EQ(r.summary.status, "complete");
  EXPECT_TRUE(fs::exists(dir + "/002_spin.lcm"));  // not a retry: nothing was there
}

TEST(CampaignRunner, OutputFolderGuards) {
  const std::string dir = TempDir("guards");
  ASSERT_EQ(RunCampaign(kTarePlan, RigText("prop"), dir).summary.status, "complete");
  // A folder that holds a campaign is not started over without --force.
  Outcome again = RunCampaign(kTarePlan, RigText("prop"), dir);
  EXPECT_EQ(again.create.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(again.create.message().find("--resume"), std::string::npos) << again.create.message();
  // --resume of another plan is refused.
  CampaignOptions resume;
  resume.resume = true;
  Outcome other = RunCampaign(kPropPlan, RigText("prop"), dir, resume);
  EXPECT_EQ(other.create.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(other.create.message().find("another plan"), std::string::npos)
      << other.create.message();
  // --resume of a complete campaign has nothing to do.
  Outcome done = RunCampaign(kTarePlan, RigText("prop"), dir, resume);
  EXPECT_EQ(done.summary.status, "complete");
  EXPECT_EQ(done.summary.skipped_runs, 1);
  // --force replaces the logs (by rename: no temporary left behind).
  CampaignOptions force;
  force.force = true;
  EXPECT_EQ(RunCampaign(kTarePlan, RigText("prop", "", 99), dir, force).summary.status, "complete");
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 2u);
  // --resume without a campaign there.
  Outcome none = RunCampaign(kTarePlan, RigText("prop"), TempDir("guards_none"), resume);
  EXPECT_EQ(none.create.code(), StatusCode::kNotFound);
}

// campaign.json is read back by --resume from a folder that may have come
// from anyone: a log name that reaches outside the folder is refused with
// one message, and nothing is opened by it.
TEST(CampaignRunner, AHostileCampaignJsonIsRefusedOnResume) {
  const std::string dir = TempDir("hostile_json");
  ASSERT_EQ(RunCampaign(kTarePlan, RigText("prop"), dir).summary.status, "complete");
  const std::string json_path = dir + "/campaign.json";
  const nlohmann::json good = CampaignJsonOf(dir);
  for (const std::string bad : {"../outside.lcm", "/tmp/absolute.lcm", "sub/dir.lcm", "..", ".",
                                ""}) {
    nlohmann::json j = good;
    j["runs"][0]["log"] = bad;
    ASSERT_TRUE(WriteFileAtomically(json_path, j.dump()).ok());
    CampaignOptions resume;
    resume.resume = true;
    Outcome o = RunCampaign(kTarePlan, RigText("prop"), dir, resume);
    EXPECT_EQ(o.create.code(), StatusCode::kInvalidArgument) << bad << ": " << o.create.ToString();
    EXPECT_NE(o.create.message().find("runs[0]"), std::string::npos) << o.create.message();
    EXPECT_NE(o.create.message().find("is not a plain file name inside the campaign folder"),
              std::string::npos)
        << o.create.message();
  }
}

// A link planted where the recorder writes (the log, or the temporary
// name beside it that --force writes first) is refused, not followed: the
// file it points to is never touched.
TEST(CampaignRunner, ALinkPlantedAtALogPathIsRefusedNotFollowed) {
  const std::string dir = TempDir("planted_link");
  ASSERT_EQ(RunCampaign(kTarePlan, RigText("prop"), dir).summary.status, "complete");
  const std::string log = CampaignJsonOf(dir)["runs"][0]["log"].get<std::string>();
  const std::string victim = TempDir("planted_link_victim") + "/precious.txt";
  fs::create_directories(fs::path(victim).parent_path());
  ASSERT_TRUE(WriteFileAtomically(victim, "precious").ok());
  // --force writes LOG.tmp-PID-N first (this process's pid: the runner runs
  // in it; N counts the replacing recorders of the process) and renames it
  // over LOG. Links are planted at every N the next runs could take.
  std::vector<std::string> temps;
  for (int serial = 1; serial <= 64; ++serial) {
    temps.push_back(fmt::format("{}/{}.tmp-{}-{}", dir, log, ::getpid(), serial));
    ASSERT_EQ(::symlink(victim.c_str(), temps.back().c_str()), 0);
  }
  CampaignOptions force;
  force.force = true;
  Outcome o = RunCampaign(kTarePlan, RigText("prop"), dir, force);
  EXPECT_EQ(o.summary.status, "fault");
  ASSERT_FALSE(o.summary.faults.empty());
  EXPECT_NE(o.summary.faults[0].find("is a symbolic link"), std::string::npos)
      << o.summary.faults[0];
  EXPECT_EQ(*ReadFileToString(victim), "precious");
  for (const std::string& t : temps) fs::remove(t);
  // A dangling link at the log's own name, --force or not.
  fs::remove(dir + "/" + log);
  const std::string target = fs::path(victim).parent_path() / "created_through_link.lcm";
  ASSERT_EQ(::symlink(target.c_str(), (dir + "/" + log).c_str()), 0);
  o = RunCampaign(kTarePlan, RigText("prop"), dir, force);
  EXPECT_EQ(o.summary.status, "fault");
  EXPECT_FALSE(fs::exists(target));
  // campaign.json itself.
  fs::remove(dir + "/" + log);
  fs::remove(dir + "/campaign.json");
  ASSERT_EQ(::symlink(victim.c_str(), (dir + "/campaign.json").c_str()), 0);
  o = RunCampaign(kTarePlan, RigText("prop"), dir, force);
  EXPECT_FALSE(o.run.ok() && o.summary.status == "complete");
  EXPECT_EQ(*ReadFileToString(victim), "precious");
}

TEST(CampaignRunner, EveryRunIsValidatedBeforeAnythingMoves) {
  // The last run's rate is beyond the rig's limit: refused at Create.
  const std::string plan = std::string(kTarePlan) +
                           "[[configs]]\nkind = \"tare\"\nconfig = \"fast\"\nsettle_s = 5\n"
                           "rates_rad_per_s = [45.0]\n";
  const std::string dir = TempDir("validate");
  Outcome o = RunCampaign(plan, RigText("prop"), dir);
  EXPECT_EQ(o.create.code(), StatusCode::kOutOfRange);
  EXPECT_EQ(o.create.message().rfind("plan.toml:14:20: ", 0), 0u) << o.create.message();
  EXPECT_FALSE(fs::exists(dir));  // nothing written
  // A wing plan on a propeller rig.
  Outcome w = RunCampaign(kWingPlan, RigText("prop"), dir);
  EXPECT_EQ(w.create.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(w.create.message().find("payload = \"wing\""), std::string::npos) << w.create.message();
}

TEST(LogRecorder, BackPressureLosesNothingAndAFullQueueCountsLosses) {
  const std::vector<uint8_t> msg(100, 0x5a);
  const std::string ch = "TEST_BYTES";
  for (bool block : {true, false}) {
    LogRecorderOptions o;
    o.path = TempDir(block ? "rec_block" : "rec_lossy") + ".lcm";
    fs::remove(o.path);
    o.block_when_full = block;
    o.max_queue_bytes = 1000;  // ten messages
    Result<std::unique_ptr<LogRecorder>> r = LogRecorder::Open(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    const uint64_t n = 200000;
    for (uint64_t i = 0; i < n; ++i)
      (*r)->Write(ch, static_cast<int64_t>(i), msg.data(), msg.size());
    ASSERT_TRUE((*r)->Close().ok());
    const uint64_t written = (*r)->messages(), lost = (*r)->lost();
    EXPECT_EQ(written + lost, n);
    if (block) {
      EXPECT_EQ(lost, 0u);
    } else {
      EXPECT_GT(lost, 0u);
      ASSERT_EQ((*r)->Channels().size(), 1u);
      EXPECT_EQ((*r)->Channels()[0].lost, lost);
    }
    EXPECT_EQ(ReadLog(o.path).events, written);
    // Times in order, as written.
    Result<std::unique_ptr<logio::EventLogReader>> rd = logio::EventLogReader::Open(o.path);
    ASSERT_TRUE(rd.ok());
    logio::LogEvent e;
    int64_t last = -1;
    bool ordered = true;
    while (*(*rd)->Next(&e)) {
      ordered = ordered && e.timestamp_us > last;
      last = e.timestamp_us;
    }
    EXPECT_TRUE(ordered);
  }
  // An existing log is not replaced unless asked.
  LogRecorderOptions o;
  o.path = TempDir("rec_block") + ".lcm";
  EXPECT_EQ(LogRecorder::Open(o).status().code(), StatusCode::kFailedPrecondition);
}

// --force over a finished campaign, stopped as run 2 starts (before its
// devices): run 2's earlier log is still there, byte for byte.
TEST(CampaignRunner, AStopBeforeTheDevicesStartNeverDeletesAnEarlierLog) {
  const std::string dir = TempDir("stop_keeps_earlier");
  ASSERT_EQ(RunCampaign(kFaultPlan, RigText("prop"), dir).summary.status, "complete");
  const std::string earlier = ReadText(dir + "/002_spin.lcm");
  ASSERT_FALSE(earlier.empty());
  std::atomic<bool> stop{false};
  std::atomic<int> sig{0};
  TestConsole console;
  console.stop = &stop;
  console.stop_signal = &sig;
  console.stop_before_run = 2;
  CampaignOptions force;
  force.force = true;
  Outcome o = RunCampaign(kFaultPlan, RigText("prop"), dir, force, &console, &stop, &sig);
  ASSERT_TRUE(o.run.ok()) << o.run.ToString();
  EXPECT_EQ(o.summary.status, "aborted");
  EXPECT_EQ(ReadText(dir + "/002_spin.lcm"), earlier);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

// Replacing a complete log (--force): a recording that fails, or that
// records nothing, never takes its place; one that ends well does.
TEST(LogRecorder, AFailedOrEmptyRecordingNeverReplacesAnEarlierLog) {
  const std::string dir = TempDir("rec_replace");
  fs::create_directories(dir);
  const std::string path = dir + "/001_run.lcm";
  const std::string earlier(4096, 'e');
  std::ofstream(path, std::ios::binary) << earlier;
  const std::vector<uint8_t> msg(100, 0x5a);
  LogRecorderOptions o;
  o.path = path;
  o.replace = true;
  o.block_when_full = true;
  {
    // Nothing recorded (stopped before the devices started).
    auto r = LogRecorder::Open(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE((*r)->Close().ok());
    EXPECT_FALSE((*r)->holds_log());
    EXPECT_EQ(ReadText(path), earlier);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  }
  {
    // The disk fills mid-recording.
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    auto r = LogRecorder::Open(o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    rlimit small = old;
    small.rlim_cur = 50'000;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    for (int i = 0; i < 5000 && !(*r)->failure(); ++i) {
      (*r)->Write("TEST_BYTES", i, msg.data(), msg.size());
      if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!(*r)->failure() && std::chrono::steady_clock::now() < deadline) {
      (*r)->Write("TEST_BYTES", 0, msg.data(), msg.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const std::optional<std::string> why = (*r)->failure();
    const Status closed = (*r)->Close();
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
    ASSERT_TRUE(why.has_value());
    EXPECT_NE(why->find("recording " + path + " failed"), std::string::npos) << *why;
    EXPECT_NE(why->find("File too large"), std::string::npos) << *why;
    ASSERT_FALSE(closed.ok());
    EXPECT_NE(closed.message().find(path + " was kept as it was"), std::string::npos)
        << closed.message();
    EXPECT_FALSE((*r)->holds_log());
    EXPECT_EQ(ReadText(path), earlier);
    // The failed recording is kept apart, beside it.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
  }
  {
    // A whole recording replaces it.
    o.path = dir + "/002_run.lcm";
    std::ofstream(o.path, std::ios::binary) << earlier;
    auto r = LogRecorder::Open(o);
    ASSERT_TRUE(r.ok());
    for (int i = 0; i < 10; ++i) (*r)->Write("TEST_BYTES", i, msg.data(), msg.size());
    EXPECT_TRUE((*r)->Close().ok());
    EXPECT_TRUE((*r)->holds_log());
    EXPECT_EQ(ReadLog(o.path).events, 10u);
  }
}

// An I/O error on the device the log is written to (/dev/full: ENOSPC on
// every write): failure() says so, naming the log and the reason, so the
// runtime can end the run at its next tick.
TEST(LogRecorder, AnIoErrorIsAFailureNamingTheFileAndTheReason) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  if (fd < 0) GTEST_SKIP() << "/dev/full is missing on this machine";
  auto w = logio::EventLogWriter::FromFd(fd, "/dev/full");
  ASSERT_TRUE(w.ok());
  LogRecorderOptions o;
  o.path = "/dev/full";
  o.flush_ms = 1;
  auto r = LogRecorder::Attach(o, std::move(*w));
  ASSERT_TRUE(r.ok());
  const std::vector<uint8_t> msg(100, 0x5a);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!(*r)->failure() && std::chrono::steady_clock::now() < deadline) {
    for (int i = 0; i < 200; ++i) (*r)->Write("TEST_BYTES", i, msg.data(), msg.size());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::optional<std::string> why = (*r)->failure();
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("/dev/full"), std::string::npos) << *why;
  EXPECT_NE(why->find("No space left on device"), std::string::npos) << *why;
  EXPECT_FALSE((*r)->Close().ok());
}

}  // namespace
}  // namespace samara::runtime
