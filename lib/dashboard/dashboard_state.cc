#include "lib/dashboard/dashboard_state.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lcmtypes/channels.h"
#include "lib/dashboard/rig_geometry.h"
#include "lib/logio/lcm_decode.h"
#include "lib/logio/logger.h"

namespace samara::dashboard {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// later − earlier in µs, for times a message carries: they may be anything
// (INT64_MIN, INT64_MAX), and their int64 difference would overflow
// (test/fuzz/dashboard).
double UsBetween(int64_t later, int64_t earlier) {
  return static_cast<double>(later) - static_cast<double>(earlier);
}

enum class Source : uint8_t {
  kOther,
  kForceTorque,
  kTurntable,
  kPower,
  kSupply,
  kTach,
  kRunMarker,
  kDeviceStatus,
  kSession,
  kLogInfo,
  kTurntableCommand,
  kSupplyCommand,
};

Source SourceOf(std::string_view channel) {
  static const std::pair<const char*, Source> kTable[] = {
      {channels::kForceTorque, Source::kForceTorque},
      {channels::kTurntableState, Source::kTurntable},
      {channels::kPower, Source::kPower},
      {channels::kSupplyState, Source::kSupply},
      {channels::kTachometer, Source::kTach},
      {channels::kRunMarker, Source::kRunMarker},
      {channels::kDeviceStatus, Source::kDeviceStatus},
      {channels::kSession, Source::kSession},
      {channels::kLogInfo, Source::kLogInfo},
      {channels::kTurntableCommand, Source::kTurntableCommand},
      {channels::kSupplyCommand, Source::kSupplyCommand},
  };
  for (const auto& [name, source] : kTable) {
    if (channel == name) return source;
  }
  return Source::kOther;
}

// Channels that publish periodically, so silence means a stalled sensor.
bool IsPeriodic(Source s) {
  switch (s) {
    case Source::kForceTorque:
    case Source::kTurntable:
    case Source::kPower:
    case Source::kSupply:
    case Source::kTach:
    case Source::kDeviceStatus:
    case Source::kSession:
      return true;
    default:
      return false;
  }
}

const char* PhaseName(int phase) {
  static const char* kNames[] = {"rest", "settle", "measure", "done"};
  return phase >= 0 && phase <= 3 ? kNames[phase] : "unknown";
}

const char* AxisName(reduction::WrenchAxis a) {
  static const char* kNames[] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
  return kNames[a];
}

json OrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct Channel {
  Source source = Source::kOther;
  uint64_t count = 0, bytes = 0, lost = 0, malformed = 0, overflows = 0;
  bool have_sequence = false;
  int32_t last_sequence = 0;
  int64_t first_receive = 0, last_receive = 0, last_loss_receive = 0;
  // The messages' own clock (utime), for rates per second of the rig clock
  // as `samara log` reports them (a 1 kHz cell reads 1000 Hz at --time-scale 10).
  bool rig_clock = false;
  int64_t last_utime = 0;
};

// One plotted point: sums of everything that arrived in bin_s of message time.
struct Bin {
  int64_t id = std::numeric_limits<int64_t>::min();
  uint32_t ft_n = 0, tt_n = 0, pw_n = 0, sup_n = 0, tach_n = 0;
  std::array<double, 6> ft{};
  double rate = 0, commanded = 0, setpoint = 0, setpoint_n = 0;
  double volts = 0, amps = 0, watts = 0;
  double sup_volts = 0, sup_amps = 0, sup_watts = 0;
  double tach = 0;
  void Reset(int64_t new_id) {
    *this = Bin{};
    id = new_id;
  }
};

struct Marker {
  int64_t utime = 0, receive = 0;
  int step = 0;
  std::string kind, config, wing;
  double beta_deg = kNaN, setpoint_rate = kNaN, setpoint_voltage = kNaN;
  int phase = 0;
  double planned_duration_s = kNaN;  // NaN unless plausible
  int planned_steps = 0;             // 0 unless plausible
};

struct Session {
  std::string source;  // the channel it came from; "" before any
  int64_t session_id = 0;
  std::string command, hostname, rig_name, rig_file_name, software_version, plan_file_name;
  int32_t pid = 0;
  std::string rig_text;
  bool text_truncated = false;
  uint64_t text_version = 0;
};

struct ForeignSources {
  uint64_t sessions = 0;  // distinct sessions other than the rig's
  uint64_t session_messages = 0;
  uint64_t markers = 0;  // run markers naming another session: ignored
  std::string last;      // the latest foreign session, described
};
constexpr size_t kMaxForeignIds = 64;

struct Device {
  int64_t utime = 0, receive = 0;
  std::string backend_uri, last_fault;
  int lifecycle_state = 0;
  int64_t samples = 0, dropped = 0, malformed = 0, timeouts = 0;
};

struct SupplyChannel {
  bool seen = false;
  int64_t receive = 0;
  double set_voltage = 0, set_current = 0, voltage = 0, current = 0;
  bool on = false;
};

struct LatestValues {
  int64_t utime = 0;  // the newest message time seen
  bool have_ft = false, have_tt = false, have_power = false, have_tach = false;
  std::array<double, 6> ft{};
  int32_t ft_status = 0;
  double rate = 0, commanded = 0, angle = 0;
  int32_t fault_flags = 0;
  double volts = 0, amps = 0;
  int64_t power_receive = 0;
  double tach = 0;
};

struct ClosingWindow {
  std::unique_ptr<PhaseWindow> window;
  std::shared_ptr<const PhaseWindow> rest;
  int64_t closed_receive = 0;
};

// Appends "[a,b,...]" of values in %.6g (null where not finite).
void AppendArray(std::string* out, const std::vector<double>& v) {
  out->push_back('[');
  for (size_t k = 0; k < v.size(); ++k) {
    if (k > 0) out->push_back(',');
    if (std::isfinite(v[k])) {
      fmt::format_to(std::back_inserter(*out), "{:.6g}", v[k]);
    } else {
      out->append("null");
    }
  }
  out->push_back(']');
}

// {"bin_s":…, "bin":[ids], "rate":[…], …}: the columns the page plots.
std::string SeriesJson(const std::vector<Bin>& bins, double bin_s,
                       const std::optional<reduction::LoadCellGeometry>& g) {
  constexpr int kColumns = 15;
  static const char* kNames[kColumns] = {"rate",   "commanded", "setpoint", "tach",    "fx",
                                         "fy",     "fz",        "tx",       "ty",      "tz",
                                         "thrust", "torque",    "voltage",  "current", "power"};
  std::vector<std::vector<double>> col(kColumns);
  for (auto& c : col) c.reserve(bins.size());
  std::string out = fmt::format("{{\"bin_s\":{},\"bin\":[", bin_s);
  for (size_t k = 0; k < bins.size(); ++k) {
    const Bin& b = bins[k];
    if (k > 0) out.push_back(',');
    fmt::format_to(std::back_inserter(out), "{}", b.id);
    auto mean = [](double sum, double n) { return n > 0 ? sum / n : kNaN; };
    col[0].push_back(mean(b.rate, b.tt_n));
    col[1].push_back(mean(b.commanded, b.tt_n));
    col[2].push_back(mean(b.setpoint, b.setpoint_n));
    col[3].push_back(mean(b.tach, b.tach_n));
    reduction::Wrench w{};
    for (int a = 0; a < 6; ++a) {
      w[a] = mean(b.ft[a], b.ft_n);
      col[4 + a].push_back(w[a]);
    }
    col[10].push_back(g && b.ft_n > 0 ? ThrustOf(w, *g) : kNaN);
    col[11].push_back(g && b.ft_n > 0 ? TorqueOf(w, *g) : kNaN);
    // The power sensor where there is one, else the supply's own readings.
    if (b.pw_n > 0) {
      col[12].push_back(b.volts / b.pw_n);
      col[13].push_back(b.amps / b.pw_n);
      col[14].push_back(b.watts / b.pw_n);
    } else {
      col[12].push_back(mean(b.sup_volts, b.sup_n));
      col[13].push_back(mean(b.sup_amps, b.sup_n));
      col[14].push_back(mean(b.sup_watts, b.sup_n));
    }
  }
  out.push_back(']');
  for (int c = 0; c < kColumns; ++c) {
    fmt::format_to(std::back_inserter(out), ",\"{}\":", kNames[c]);
    AppendArray(&out, col[c]);
  }
  out.push_back('}');
  return out;
}

json PointsJson(const ConfigEstimate& c) {
  json points = json::array();
  for (const LivePoint& p : c.points) {
    points.push_back({{"step", p.step},
                      {"setpoint_rate_rad_per_s", OrNull(p.setpoint_rate_rad_per_s)},
                      {"omega_rad_per_s", OrNull(p.omega_rad_per_s.mean)},
                      {"omega_sd", OrNull(p.omega_rad_per_s.sd)},
                      {"thrust_N", p.thrust_N.n > 0 ? OrNull(p.thrust_N.mean) : json(nullptr)},
                      {"thrust_sd", p.thrust_N.n > 0 ? OrNull(p.thrust_N.sd) : json(nullptr)},
                      {"torque_Nm", p.torque_Nm.n > 0 ? OrNull(p.torque_Nm.mean) : json(nullptr)},
                      {"torque_sd", p.torque_Nm.n > 0 ? OrNull(p.torque_Nm.sd) : json(nullptr)},
                      {"n_ft", p.thrust_N.n}});
  }
  return points;
}

json EstimateJson(const ConfigEstimate& c, bool with_points) {
  json e = {{"config", c.config},
            {"wing", c.wing},
            {"kind", c.kind},
            {"beta_deg", OrNull(c.beta_deg)},
            {"n_points", c.points.size()},
            {"windows_failed", c.windows_failed},
            {"C_T", nullptr},
            {"C_Q", nullptr},
            {"thrust_rmse_N", nullptr},
            {"torque_rmse_Nm", nullptr},
            {"message", c.message}};
  if (c.fit) {
    e["C_T"] = {{"value", c.fit->C_T.value}, {"se", c.fit->C_T.se}, {"unit", "N s^2"}};
    e["C_Q"] = {{"value", c.fit->C_Q.value}, {"se", c.fit->C_Q.se}, {"unit", "N m s^2"}};
    e["thrust_rmse_N"] = OrNull(c.fit->thrust.rmse);
    e["torque_rmse_Nm"] = OrNull(c.fit->torque.rmse);
    e["method"] = c.fit->method;
  }
  if (with_points) e["points"] = PointsJson(c);
  return e;
}

}  // namespace

struct DashboardState::Impl {
  explicit Impl(const DashboardOptions& o)
      : options(o),
        bin_us(std::max<int64_t>(1000, static_cast<int64_t>(std::llround(o.bin_s * 1e6)))),
        bins(static_cast<size_t>(std::max(2.0, std::ceil(o.window_s / o.bin_s)))),
        estimator(o.max_points, o.max_configs) {}

  const DashboardOptions options;
  const int64_t bin_us;

  // ---- feeding side, under `mu` ----
  mutable std::mutex mu;
  std::map<std::string, Channel, std::less<>> channels;
  FeedCounters counters;
  LatestValues latest;
  std::optional<Marker> marker;
  int first_step = 0;
  int64_t first_step_utime = 0, step_start_utime = 0;
  Session session;
  // The rig's session is the one announcing on SAMARA_SESSION; another
  // takes its place only once it has been silent for kSessionQuietUs (the
  // rig restarted). Any other session heard meanwhile, and run markers
  // naming one, are foreign: counted, shown, never followed.
  static constexpr int64_t kSessionQuietUs = 5'000'000;
  int64_t session_heard_rx = 0;
  ForeignSources foreign;
  std::set<int64_t> foreign_ids;  // at most kMaxForeignIds; more are counted
  std::map<std::string, Device, std::less<>> devices;
  std::array<SupplyChannel, 8> supply{};
  std::vector<Bin> bins;
  bool have_head = false;
  int64_t head_id = 0;
  uint64_t stale_samples = 0;  // consecutive samples far behind the plot head
  std::unique_ptr<PhaseWindow> open_rest, open_measure;
  std::shared_ptr<const PhaseWindow> last_rest;
  std::deque<ClosingWindow> closing;
  uint64_t windows_dropped = 0;
  bool power_seen = false;
  std::optional<CampaignStatus> campaign_status;
  // Decoding scratch, reused so a warm decode does not allocate.
  samara::force_torque_t ft_msg{};
  samara::turntable_state_t tt_msg{};
  samara::power_t power_msg{};
  samara::supply_state_t supply_msg{};
  samara::tachometer_t tach_msg{};
  samara::run_marker_t marker_msg{};
  samara::device_status_t status_msg{};
  samara::session_info_t session_msg{};
  samara::log_info_t log_info_msg{};
  samara::turntable_command_t tt_cmd_msg{};
  samara::supply_command_t supply_cmd_msg{};

  // ---- reading side, under `tick_mu` (one Update at a time) ----
  std::mutex tick_mu;
  LiveEstimator estimator;
  uint64_t parsed_text_version = 0;
  std::string geometry_message = "no rig file seen yet (SAMARA_SESSION or SAMARA_LOG_INFO)";
  struct RateEntry {
    int64_t wall;
    uint64_t count;
    int64_t utime;
  };
  std::map<std::string, std::deque<RateEntry>, std::less<>> rate_history;
  std::deque<std::pair<int64_t, int64_t>> clock_history;  // (wall, message utime)
  bool have_sent = false;
  int64_t last_sent_id = 0;

  // ---- publication, under `snap_mu` ----
  mutable std::mutex snap_mu;
  mutable std::condition_variable snap_cv;
  std::shared_ptr<const Snapshot> snapshot = std::make_shared<Snapshot>();
  std::optional<reduction::LoadCellGeometry> published_geometry;
  bool closed = false;
  mutable std::shared_ptr<const std::string> history;
  mutable uint64_t history_version = std::numeric_limits<uint64_t>::max();

  // ------------------------------------------------------------------
  Channel& ChannelFor(std::string_view name, Source source) {
    auto it = channels.find(name);
    if (it != channels.end()) return it->second;
    if (channels.size() >= options.max_channels) {
      it = channels.find(std::string_view("(other)"));
      if (it == channels.end()) it = channels.emplace("(other)", Channel{}).first;
      return it->second;
    }
    Channel c;
    c.source = source;
    return channels.emplace(std::string(name), c).first->second;
  }

  // One message on `name`; utime is its own time stamp (0 when it has none).
  Channel& Count(std::string_view name, Source source, size_t bytes, int64_t receive,
                 int64_t utime = 0) {
    Channel& c = ChannelFor(name, source);
    if (c.count == 0) c.first_receive = receive;
    ++c.count;
    c.bytes += bytes;
    c.last_receive = receive;
    if (utime > 0) {
      c.rig_clock = true;
      c.last_utime = std::max(c.last_utime, utime);
    }
    ++counters.messages;
    return c;
  }

  void Sequence(Channel& c, int32_t sequence, int64_t receive) {
    if (c.have_sequence) {
      const uint64_t gap = logio::SequenceGap(c.last_sequence, sequence);
      if (gap > 0) {
        c.lost += gap;
        counters.sequence_lost += gap;
        c.last_loss_receive = receive;
      }
    }
    c.have_sequence = true;
    c.last_sequence = sequence;
  }

  void SeeUtime(int64_t utime) { latest.utime = std::max(latest.utime, utime); }

  // The bin of a sample time, advancing the ring; nullptr when the sample is
  // older than the window (a clock that jumped back resets the plots).
  Bin* BinFor(int64_t utime) {
    // Floor division without negating: a message may carry any utime,
    // INT64_MIN included (test/fuzz/dashboard).
    const int64_t id = utime / bin_us - (utime % bin_us < 0 ? 1 : 0);
    const int64_t n = static_cast<int64_t>(bins.size());
    if (!have_head || id - head_id >= n) {
      for (Bin& b : bins) b = Bin{};
      have_head = true;
      head_id = id;
      bins[static_cast<size_t>(((id % n) + n) % n)].Reset(id);
    } else if (id > head_id) {
      for (int64_t k = head_id + 1; k <= id; ++k)
        bins[static_cast<size_t>(((k % n) + n) % n)].Reset(k);
      head_id = id;
    } else if (id <= head_id - n) {
      if (++stale_samples > 1000) {  // a new clock (a restarted simulator): start over
        have_head = false;
        stale_samples = 0;
      }
      return nullptr;
    }
    stale_samples = 0;
    Bin& b = bins[static_cast<size_t>(((id % n) + n) % n)];
    return b.id == id ? &b : nullptr;
  }

  template <typename Fn>
  void ForEachWindow(int64_t utime, Fn fn) {
    if (open_rest) fn(*open_rest);
    if (open_measure) fn(*open_measure);
    for (ClosingWindow& c : closing) {
      if (utime < c.window->end_utime) fn(*c.window);
    }
  }

  // ---- typed ingestion (under mu) ----
  void Ingest(std::string_view ch, const samara::force_torque_t& m, size_t bytes, int64_t rx) {
    Channel& c = Count(ch, Source::kForceTorque, bytes, rx, m.utime);
    Sequence(c, m.sequence, rx);
    SeeUtime(m.utime);
    latest.have_ft = true;
    for (int a = 0; a < 3; ++a) {
      latest.ft[a] = m.force[a];
      latest.ft[3 + a] = m.torque[a];
    }
    latest.ft_status = m.status;
    if (Bin* b = BinFor(m.utime)) {
      ++b->ft_n;
      for (int a = 0; a < 6; ++a) b->ft[a] += latest.ft[a];
    }
    reduction::WrenchSample s{m.utime, latest.ft};
    ForEachWindow(m.utime, [&](PhaseWindow& w) { w.wrench.Add(s); });
  }

  void Ingest(std::string_view ch, const samara::turntable_state_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kTurntable, bytes, rx, m.utime);
    SeeUtime(m.utime);
    latest.have_tt = true;
    latest.rate = m.rate_rad_per_s;
    latest.commanded = m.commanded_rate_rad_per_s;
    latest.angle = m.angle_rad;
    latest.fault_flags = m.fault_flags;
    if (Bin* b = BinFor(m.utime)) {
      ++b->tt_n;
      b->rate += m.rate_rad_per_s;
      b->commanded += m.commanded_rate_rad_per_s;
      if (marker && std::isfinite(marker->setpoint_rate) && marker->phase != 3) {
        b->setpoint += marker->setpoint_rate;
        ++b->setpoint_n;
      }
    }
    reduction::RateSample s{m.utime, m.rate_rad_per_s};
    ForEachWindow(m.utime, [&](PhaseWindow& w) { w.rate.Add(s); });
  }

  void Ingest(std::string_view ch, const samara::power_t& m, size_t bytes, int64_t rx) {
    Channel& c = Count(ch, Source::kPower, bytes, rx, m.utime);
    Sequence(c, m.sequence, rx);
    SeeUtime(m.utime);
    power_seen = true;
    latest.have_power = true;
    latest.volts = m.voltage_V;
    latest.amps = m.current_A;
    latest.power_receive = rx;
    if (Bin* b = BinFor(m.utime)) {
      ++b->pw_n;
      b->volts += m.voltage_V;
      b->amps += m.current_A;
      b->watts += m.voltage_V * m.current_A;
    }
    ForEachWindow(m.utime, [&](PhaseWindow& w) {
      w.voltage.Add({m.utime, m.voltage_V});
      w.current.Add({m.utime, m.current_A});
    });
  }

  // The supply channel that powers the rig: one whose output is on, else 1.
  bool IsPlottedSupplyChannel(int ch) const {
    bool any_on = false;
    for (const SupplyChannel& s : supply) any_on = any_on || (s.seen && s.on);
    return any_on ? supply[static_cast<size_t>(ch)].on : ch == 1;
  }

  void Ingest(std::string_view ch, const samara::supply_state_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kSupply, bytes, rx, m.utime);
    SeeUtime(m.utime);
    if (m.channel < 1 || m.channel >= static_cast<int>(supply.size())) return;
    SupplyChannel& s = supply[static_cast<size_t>(m.channel)];
    s.seen = true;
    s.receive = rx;
    s.set_voltage = m.set_voltage_V;
    s.set_current = m.set_current_A;
    s.voltage = m.measured_voltage_V;
    s.current = m.measured_current_A;
    s.on = m.output_on != 0;
    if (!IsPlottedSupplyChannel(m.channel)) return;
    if (Bin* b = BinFor(m.utime)) {
      ++b->sup_n;
      b->sup_volts += s.voltage;
      b->sup_amps += s.current;
      b->sup_watts += s.voltage * s.current;
    }
    if (!power_seen) {
      ForEachWindow(m.utime, [&](PhaseWindow& w) {
        w.voltage.Add({m.utime, s.voltage});
        w.current.Add({m.utime, s.current});
      });
    }
  }

  void Ingest(std::string_view ch, const samara::tachometer_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kTach, bytes, rx, m.utime);
    SeeUtime(m.utime);
    latest.have_tach = true;
    latest.tach = m.omega_rad_per_s;
    if (Bin* b = BinFor(m.utime)) {
      ++b->tach_n;
      b->tach += m.omega_rad_per_s;
    }
  }

  void Ingest(std::string_view ch, const samara::run_marker_t& m, size_t bytes, int64_t rx) {
    Channel& c = Count(ch, Source::kRunMarker, bytes, rx, m.utime);
    if (m.phase < 0 || m.phase > 3) {
      ++c.malformed;
      return;
    }
    if (m.session_id != 0 && session.source == channels::kSession &&
        m.session_id != session.session_id) {
      ++foreign.markers;  // another session's schedule: not the rig's progress
      return;
    }
    if (m.session_id != 0 && m.session_id == session.session_id) session_heard_rx = rx;
    SeeUtime(m.utime);
    if (marker && marker->utime == m.utime && marker->phase == m.phase && marker->step == m.step &&
        marker->config == m.config) {
      return;  // the same marker again
    }
    // The phase that ends: a MEASURE window goes to the reduction once its
    // late samples are in; a REST window is kept for the windows after it.
    if (open_measure) {
      open_measure->end_utime = m.utime;
      closing.push_back({std::move(open_measure), last_rest, rx});
      while (closing.size() > 4) {
        closing.pop_front();
        ++windows_dropped;
      }
    }
    if (open_rest) {
      open_rest->end_utime = m.utime;
      last_rest = std::shared_ptr<const PhaseWindow>(std::move(open_rest));
    }
    const bool new_run = !marker || m.config != marker->config || m.step < marker->step;
    if (new_run) {
      first_step = m.step;
      first_step_utime = m.utime;
      step_start_utime = m.utime;
    } else if (m.step != marker->step) {
      step_start_utime = m.utime;
    }
    Marker k;
    k.utime = m.utime;
    k.receive = rx;
    k.step = m.step;
    k.kind = m.kind;
    k.config = m.config;
    k.wing = m.wing;
    k.beta_deg = m.beta_deg;
    k.setpoint_rate = m.setpoint_rate_rad_per_s;
    k.setpoint_voltage = m.setpoint_voltage_V;
    k.phase = m.phase;
    // Older publishers leave these unset: use them only when plausible.
    if (std::isfinite(m.planned_duration_s) &&
        (m.planned_duration_s == 0.0 || m.planned_duration_s >= 1e-3) &&
        m.planned_duration_s < 1e7) {
      k.planned_duration_s = m.planned_duration_s;
    }
    if (m.planned_steps > 0 && m.planned_steps <= 1000000) k.planned_steps = m.planned_steps;
    auto open = [&](std::unique_ptr<PhaseWindow>* w) {
      *w = std::make_unique<PhaseWindow>(options.max_window_samples);
      (*w)->marker.utime = m.utime;
      (*w)->marker.step = m.step;
      (*w)->marker.config = m.config;
      (*w)->marker.wing = m.wing;
      (*w)->marker.beta_deg = m.beta_deg;
      (*w)->marker.setpoint_rate_rad_per_s = m.setpoint_rate_rad_per_s;
      (*w)->marker.setpoint_voltage_V = m.setpoint_voltage_V;
      (*w)->marker.phase = static_cast<reduction::Phase>(m.phase);
      (*w)->kind = m.kind;
    };
    if (m.phase == samara::run_marker_t::PHASE_REST) open(&open_rest);
    if (m.phase == samara::run_marker_t::PHASE_MEASURE) open(&open_measure);
    marker = std::move(k);
  }

  void Ingest(std::string_view ch, const samara::device_status_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kDeviceStatus, bytes, rx, m.utime);
    auto it = devices.find(m.device);
    if (it == devices.end()) {
      if (devices.size() >= options.max_devices) return;
      it = devices.emplace(m.device, Device{}).first;
    }
    Device& d = it->second;
    d.utime = m.utime;
    d.receive = rx;
    d.backend_uri = m.backend_uri;
    d.last_fault = m.last_fault;
    d.lifecycle_state = m.lifecycle_state;
    d.samples = m.samples;
    d.dropped = m.dropped;
    d.malformed = m.malformed;
    d.timeouts = m.timeouts;
  }

  void SetRigText(const std::string& text) {
    const bool truncated = text.size() > options.max_text_bytes;
    if (truncated ? session.text_truncated : text == session.rig_text) return;
    session.text_truncated = truncated;
    session.rig_text = truncated ? std::string() : text;
    ++session.text_version;
  }

  void Ingest(std::string_view ch, const samara::session_info_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kSession, bytes, rx, m.utime);
    const bool rig_quiet = rx - session_heard_rx > kSessionQuietUs;
    if (session.source == channels::kSession && m.session_id != session.session_id && !rig_quiet) {
      ++foreign.session_messages;
      if (!foreign_ids.count(m.session_id)) {
        ++foreign.sessions;
        if (foreign_ids.size() < kMaxForeignIds) foreign_ids.insert(m.session_id);
      }
      foreign.last = fmt::format("session {:016x} (samara {} of rig '{}' on host {}, pid {})",
                                 static_cast<uint64_t>(m.session_id), m.command, m.rig_name,
                                 m.hostname, m.pid);
      return;
    }
    session_heard_rx = rx;
    SeeUtime(m.utime);
    session.source = channels::kSession;
    session.session_id = m.session_id;
    session.command = m.command;
    session.hostname = m.hostname;
    session.pid = m.pid;
    session.rig_name = m.rig_name;
    session.rig_file_name = m.rig_file_name;
    session.software_version = m.software_version;
    session.plan_file_name = m.plan_file_name;
    SetRigText(m.rig_file_toml);
  }

  void Ingest(std::string_view ch, const samara::log_info_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kLogInfo, bytes, rx, m.utime);
    // A replayed samara log describes its rig here; a live session wins.
    if (session.source == channels::kSession) return;
    session.source = channels::kLogInfo;
    session.hostname = m.hostname;
    session.rig_file_name = m.rig_file_name;
    session.software_version = m.software_version;
    session.command = "log";
    SetRigText(m.rig_file_toml);
  }

  void Ingest(std::string_view ch, const samara::turntable_command_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kTurntableCommand, bytes, rx, m.utime);
  }
  void Ingest(std::string_view ch, const samara::supply_command_t& m, size_t bytes, int64_t rx) {
    Count(ch, Source::kSupplyCommand, bytes, rx, m.utime);
  }

  template <typename Msg>
  void Decode(std::string_view ch, Source source, Msg* scratch, const void* data, size_t size,
              int64_t rx) {
    // DecodeLcm: lcm-gen's decode() would throw (or worse) on hostile
    // string lengths and array counts (test/fuzz/dashboard).
    if (size > static_cast<size_t>(std::numeric_limits<int>::max()) ||
        logio::DecodeLcm(*scratch, data, size) != static_cast<int>(size)) {
      Channel& c = Count(ch, source, size, rx);
      ++c.malformed;
      ++counters.decode_errors;
      return;
    }
    Ingest(ch, *scratch, size, rx);
  }

  void OnEncoded(std::string_view ch, const void* data, size_t size, int64_t rx) {
    if (ch == "LCM_SELF_TEST") return;  // udpm's own start-up probe, not rig traffic
    const Source source = SourceOf(ch);
    std::lock_guard<std::mutex> lock(mu);
    switch (source) {
      case Source::kForceTorque:
        return Decode(ch, source, &ft_msg, data, size, rx);
      case Source::kTurntable:
        return Decode(ch, source, &tt_msg, data, size, rx);
      case Source::kPower:
        return Decode(ch, source, &power_msg, data, size, rx);
      case Source::kSupply:
        return Decode(ch, source, &supply_msg, data, size, rx);
      case Source::kTach:
        return Decode(ch, source, &tach_msg, data, size, rx);
      case Source::kRunMarker:
        return Decode(ch, source, &marker_msg, data, size, rx);
      case Source::kDeviceStatus:
        return Decode(ch, source, &status_msg, data, size, rx);
      case Source::kSession:
        return Decode(ch, source, &session_msg, data, size, rx);
      case Source::kLogInfo:
        return Decode(ch, source, &log_info_msg, data, size, rx);
      case Source::kTurntableCommand:
        return Decode(ch, source, &tt_cmd_msg, data, size, rx);
      case Source::kSupplyCommand:
        return Decode(ch, source, &supply_cmd_msg, data, size, rx);
      case Source::kOther:
        Count(ch, source, size, rx);
        return;
    }
  }

  template <typename Msg>
  void OnTyped(std::string_view ch, const Msg& m, int64_t rx) {
    const size_t bytes = static_cast<size_t>(m.getEncodedSize());
    std::lock_guard<std::mutex> lock(mu);
    Ingest(ch, m, bytes, rx);
  }

  // ---- reading side ----
  struct Copy {
    std::vector<std::pair<std::string, Channel>> channels;
    FeedCounters counters;
    LatestValues latest;
    std::optional<Marker> marker;
    int first_step = 0;
    int64_t first_step_utime = 0, step_start_utime = 0;
    Session session;  // rig_text only when it changed
    ForeignSources foreign;
    std::vector<std::pair<std::string, Device>> devices;
    std::array<SupplyChannel, 8> supply{};
    std::vector<Bin> new_bins;
    std::vector<ClosingWindow> ready;
    uint64_t windows_dropped = 0;
    std::optional<CampaignStatus> campaign_status;
  };

  Copy TakeCopy(int64_t wall) {
    Copy c;
    std::lock_guard<std::mutex> lock(mu);
    c.channels.reserve(channels.size());
    for (const auto& [name, ch] : channels) c.channels.emplace_back(name, ch);
    c.counters = counters;
    c.latest = latest;
    c.marker = marker;
    c.campaign_status = campaign_status;
    c.first_step = first_step;
    c.first_step_utime = first_step_utime;
    c.step_start_utime = step_start_utime;
    // Every field but the rig text, which is copied only when it changed.
    c.foreign = foreign;
    c.session.source = session.source;
    c.session.session_id = session.session_id;
    c.session.command = session.command;
    c.session.hostname = session.hostname;
    c.session.rig_name = session.rig_name;
    c.session.rig_file_name = session.rig_file_name;
    c.session.software_version = session.software_version;
    c.session.plan_file_name = session.plan_file_name;
    c.session.pid = session.pid;
    c.session.text_truncated = session.text_truncated;
    c.session.text_version = session.text_version;
    if (session.text_version != parsed_text_version) c.session.rig_text = session.rig_text;
    for (const auto& [name, d] : devices) c.devices.emplace_back(name, d);
    c.supply = supply;
    // Bins complete once two more have started (late samples of a slower
    // sensor still land in them).
    if (have_head) {
      const int64_t n = static_cast<int64_t>(bins.size());
      const int64_t last = head_id - 2;
      // The first snapshot with data carries the whole window.
      int64_t first = have_sent ? last_sent_id + 1 : head_id - n + 1;
      first = std::max(first, head_id - n + 1);
      for (int64_t id = first; id <= last; ++id) {
        const Bin& b = bins[static_cast<size_t>(((id % n) + n) % n)];
        if (b.id == id) c.new_bins.push_back(b);
      }
      if (last >= first) {
        last_sent_id = last;
        have_sent = true;
      }
    }
    // A closed window is reduced once samples that arrive late have had
    // 0.3 s of wall time to land in it.
    while (!closing.empty() && wall - closing.front().closed_receive >= 300000) {
      c.ready.push_back(std::move(closing.front()));
      closing.pop_front();
    }
    c.windows_dropped = windows_dropped;
    return c;
  }

  struct Rates {
    double wall_hz = 0.0;  // per second of the host's receive clock
    double rig_hz = 0.0;   // per second of the messages' own clock; wall_hz without one
  };
  Rates RatesOf(const std::string& name, const Channel& ch, int64_t wall) {
    auto& h = rate_history[name];
    h.push_back({wall, ch.count, ch.last_utime});
    const int64_t window_us = static_cast<int64_t>(options.rate_window_s * 1e6);
    while (h.size() > 2 && h[1].wall <= wall - window_us) h.pop_front();
    Rates r;
    if (h.size() < 2 || h.back().wall <= h.front().wall) {
      r.wall_hz =
          ch.count > 1 && ch.last_receive > ch.first_receive
              ? (ch.count - 1) * 1e6 / static_cast<double>(ch.last_receive - ch.first_receive)
              : 0.0;
      r.rig_hz = r.wall_hz;
      return r;
    }
    const double messages = static_cast<double>(h.back().count - h.front().count);
    r.wall_hz = messages * 1e6 / static_cast<double>(h.back().wall - h.front().wall);
    const double rig_us = UsBetween(h.back().utime, h.front().utime);
    r.rig_hz = ch.rig_clock && rig_us > 0 ? messages * 1e6 / rig_us : r.wall_hz;
    return r;
  }

  json ProgressJson(const Copy& c, double rig_clock_rate) const {
    if (!c.marker) return nullptr;
    const Marker& m = *c.marker;
    const double elapsed = std::max(0.0, UsBetween(c.latest.utime, m.utime) * 1e-6);
    json p = {{"kind", m.kind},
              {"config", m.config},
              {"wing", m.wing},
              {"beta_deg", OrNull(m.beta_deg)},
              {"step", m.step},
              {"planned_steps", m.planned_steps > 0 ? json(m.planned_steps) : json(nullptr)},
              {"phase", PhaseName(m.phase)},
              {"setpoint_rate_rad_per_s", OrNull(m.setpoint_rate)},
              {"setpoint_voltage_V", OrNull(m.setpoint_voltage)},
              {"phase_elapsed_s", elapsed},
              {"phase_planned_s", OrNull(m.planned_duration_s)},
              {"phase_remaining_s", nullptr},
              {"run_remaining_s", nullptr},
              {"eta_wall_s", nullptr},
              {"rig_clock_rate", OrNull(rig_clock_rate)}};
    double phase_left = kNaN;
    if (std::isfinite(m.planned_duration_s)) {
      phase_left = std::max(0.0, m.planned_duration_s - elapsed);
      p["phase_remaining_s"] = phase_left;
    }
    double run_left = kNaN;
    if (m.phase == samara::run_marker_t::PHASE_DONE) {
      run_left = 0.0;
    } else if (m.planned_steps > 0 && std::isfinite(phase_left)) {
      // The steps still to come at the mean length of those done so far.
      const int steps_left = std::max(0, m.planned_steps - m.step - 1);
      if (steps_left == 0) {
        run_left = phase_left;
      } else if (m.step > c.first_step && c.step_start_utime > c.first_step_utime) {
        const double mean_step_s =
            UsBetween(c.step_start_utime, c.first_step_utime) * 1e-6 / (m.step - c.first_step);
        run_left = phase_left + steps_left * mean_step_s;
      }
    }
    if (std::isfinite(run_left)) {
      p["run_remaining_s"] = run_left;
      if (std::isfinite(rig_clock_rate) && rig_clock_rate > 0) {
        p["eta_wall_s"] = run_left / rig_clock_rate;
      }
    }
    return p;
  }

  std::shared_ptr<const Snapshot> Update(int64_t wall) {
    std::lock_guard<std::mutex> tick_lock(tick_mu);
    Copy c = TakeCopy(wall);

    // The rig file: geometry for thrust and torque.
    if (c.session.text_version != parsed_text_version) {
      parsed_text_version = c.session.text_version;
      std::optional<reduction::LoadCellGeometry> g;
      if (c.session.text_truncated) {
        geometry_message =
            fmt::format("the rig file text is over {} bytes; not read", options.max_text_bytes);
      } else {
        auto parsed = GeometryFromRigText(c.session.rig_text, c.session.rig_file_name);
        if (!parsed.ok()) {
          geometry_message = parsed.status().message();
        } else if (!parsed->has_value()) {
          geometry_message = "the rig file has no [load_cell_geometry] or [sim.load_cell] table";
        } else {
          g = **parsed;
          geometry_message.clear();
        }
      }
      estimator.SetGeometry(g);
    }
    for (ClosingWindow& w : c.ready) estimator.AddWindow(w.rest, std::move(*w.window));
    const std::optional<reduction::LoadCellGeometry>& geometry = estimator.geometry();

    // Message time against wall time: how fast the rig's clock runs (a
    // simulated bench at --time-scale 10 runs at 10).
    double rig_clock_rate = kNaN;
    if (c.latest.utime > 0) {
      clock_history.emplace_back(wall, c.latest.utime);
      while (clock_history.size() > 2 && clock_history[1].first <= wall - 5000000) {
        clock_history.pop_front();
      }
      const auto& [w0, u0] = clock_history.front();
      const auto& [w1, u1] = clock_history.back();
      if (w1 - w0 >= 500000 && u1 > u0) rig_clock_rate = static_cast<double>(u1 - u0) / (w1 - w0);
    }

    json j;
    j["utime"] = c.latest.utime > 0 ? json(c.latest.utime) : json(nullptr);
    j["wall_utime"] = wall;
    json channels_json = json::object();
    for (const auto& [name, ch] : c.channels) {
      const Rates rates = RatesOf(name, ch, wall);
      const double age_s = (wall - ch.last_receive) * 1e-6;
      // Silence is judged on the wall clock: ten periods, at least stale_min_s.
      const bool stale =
          IsPeriodic(ch.source) &&
          age_s > std::max(options.stale_min_s, rates.wall_hz > 0 ? 10.0 / rates.wall_hz : 0.0);
      const bool lost_recent =
          ch.last_loss_receive > 0 && wall - ch.last_loss_receive < options.loss_highlight_s * 1e6;
      channels_json[name] = {{"count", ch.count},
                             {"rate_Hz", rates.rig_hz},
                             {"rate_wall_Hz", rates.wall_hz},
                             {"clock", ch.rig_clock ? "rig" : "host"},
                             {"lost", ch.lost},
                             {"lost_recent", lost_recent},
                             {"malformed", ch.malformed},
                             {"bytes", ch.bytes},
                             {"age_s", age_s},
                             {"stale", stale},
                             {"periodic", IsPeriodic(ch.source)}};
    }
    j["channels"] = std::move(channels_json);
    j["phase"] = c.marker ? json(PhaseName(c.marker->phase)) : json(nullptr);
    j["step"] = c.marker ? json(c.marker->step) : json(nullptr);
    j["config"] = c.marker ? json(c.marker->config) : json(nullptr);
    j["progress"] = ProgressJson(c, rig_clock_rate);
    if (c.campaign_status) {
      const CampaignStatus& cs = *c.campaign_status;
      j["campaign_progress"] = {
          {"run", cs.run},
          {"runs", cs.runs},
          {"config", cs.config},
          {"elapsed_wall_s", OrNull(cs.elapsed_wall_s)},
          {"eta_wall_s", cs.eta_wall_s >= 0 ? OrNull(cs.eta_wall_s) : json(nullptr)}};
    } else {
      j["campaign_progress"] = nullptr;
    }
    const LatestValues& l = c.latest;
    j["turntable_rate_rad_per_s"] = l.have_tt ? OrNull(l.rate) : json(nullptr);
    j["turntable_commanded_rad_per_s"] = l.have_tt ? OrNull(l.commanded) : json(nullptr);
    j["turntable_fault_flags"] = l.have_tt ? json(l.fault_flags) : json(nullptr);
    j["setpoint_rate_rad_per_s"] = c.marker ? OrNull(c.marker->setpoint_rate) : json(nullptr);
    j["tach_rad_per_s"] = l.have_tach ? OrNull(l.tach) : json(nullptr);
    if (l.have_ft) {
      j["force_N"] = {OrNull(l.ft[0]), OrNull(l.ft[1]), OrNull(l.ft[2])};
      j["torque_Nm"] = {OrNull(l.ft[3]), OrNull(l.ft[4]), OrNull(l.ft[5])};
      j["load_cell_status"] = l.ft_status;
    } else {
      j["force_N"] = j["torque_Nm"] = j["load_cell_status"] = nullptr;
    }
    j["thrust_N"] = l.have_ft && geometry ? OrNull(ThrustOf(l.ft, *geometry)) : json(nullptr);
    j["drag_torque_Nm"] = l.have_ft && geometry ? OrNull(TorqueOf(l.ft, *geometry)) : json(nullptr);

    // Voltage, current and power: the power sensor while it publishes, else
    // the supply's channel that is on (else channel 1).
    json volts = nullptr, amps = nullptr, watts = nullptr, power_source = nullptr;
    if (l.have_power && wall - l.power_receive < 2000000) {
      volts = OrNull(l.volts);
      amps = OrNull(l.amps);
      watts = OrNull(l.volts * l.amps);
      power_source = channels::kPower;
    } else {
      int chosen = 0;
      for (int k = 1; k < static_cast<int>(c.supply.size()); ++k) {
        if (c.supply[k].seen && c.supply[k].on && chosen == 0) chosen = k;
      }
      if (chosen == 0 && c.supply[1].seen) chosen = 1;
      if (chosen > 0) {
        const SupplyChannel& s = c.supply[static_cast<size_t>(chosen)];
        volts = OrNull(s.voltage);
        amps = OrNull(s.current);
        watts = OrNull(s.voltage * s.current);
        power_source = fmt::format("{} channel {}", channels::kSupplyState, chosen);
      }
    }
    j["voltage_V"] = volts;
    j["current_A"] = amps;
    j["power_W"] = watts;
    j["power_source"] = power_source;
    json supply_json = json::array();
    for (int k = 1; k < static_cast<int>(c.supply.size()); ++k) {
      const SupplyChannel& s = c.supply[static_cast<size_t>(k)];
      if (!s.seen) continue;
      supply_json.push_back({{"channel", k},
                             {"output_on", s.on},
                             {"set_voltage_V", OrNull(s.set_voltage)},
                             {"set_current_A", OrNull(s.set_current)},
                             {"voltage_V", OrNull(s.voltage)},
                             {"current_A", OrNull(s.current)}});
    }
    j["supply"] = std::move(supply_json);

    json devices_json = json::object();
    static const char* kStates[] = {"unconfigured", "configured", "active", "fault"};
    for (const auto& [name, d] : c.devices) {
      devices_json[name] = {
          {"state", d.lifecycle_state >= 0 && d.lifecycle_state <= 3 ? kStates[d.lifecycle_state]
                                                                     : "unknown"},
          {"backend_uri", d.backend_uri},
          {"samples", d.samples},
          {"dropped", d.dropped},
          {"malformed", d.malformed},
          {"timeouts", d.timeouts},
          {"last_fault", d.last_fault},
          {"age_s", (wall - d.receive) * 1e-6}};
    }
    j["devices"] = std::move(devices_json);

    const Session& s = c.session;
    json rig = {{"source", s.source.empty() ? json(nullptr) : json(s.source)},
                {"name", s.rig_name},
                {"file", s.rig_file_name},
                {"command", s.command},
                {"hostname", s.hostname},
                {"pid", s.pid},
                {"session_id", s.session_id},
                {"software_version", s.software_version},
                {"plan_file", s.plan_file_name},
                {"geometry", nullptr},
                {"message", geometry_message}};
    if (geometry) {
      rig["geometry"] = {{"arm_m", geometry->arm_m},
                         {"thrust_axis", AxisName(geometry->thrust_axis)},
                         {"thrust_sign", geometry->thrust_sign},
                         {"torque_sign", geometry->torque_sign}};
    }
    j["rig"] = std::move(rig);
    uint64_t commands = 0;
    for (const auto& [name, ch] : c.channels) {
      if (name == channels::kTurntableCommand || name == channels::kSupplyCommand)
        commands += ch.count;
    }
    j["foreign"] = {{"sessions", c.foreign.sessions},
                    {"session_messages", c.foreign.session_messages},
                    {"markers_ignored", c.foreign.markers},
                    {"last_session", c.foreign.last.empty() ? json(nullptr) : json(c.foreign.last)},
                    {"commands", commands}};

    // The current run's: none yet when a new configuration has started and
    // its first window has not completed (the last one's is in `campaign`).
    const ConfigEstimate* current = estimator.current();
    const bool current_run =
        current != nullptr &&
        (!c.marker || (current->config == c.marker->config && current->kind == c.marker->kind));
    j["estimates"] = current_run ? EstimateJson(*current, true) : json(nullptr);
    json campaign = json::array();
    for (const ConfigEstimate& e : estimator.configs()) campaign.push_back(EstimateJson(e, false));
    j["campaign"] = std::move(campaign);
    j["dashboard"] = {{"messages", c.counters.messages},
                      {"decode_errors", c.counters.decode_errors},
                      {"feed_overflows", c.counters.feed_overflows},
                      {"windows_reduced", estimator.windows()},
                      {"windows_dropped", c.windows_dropped},
                      {"memory_bound_bytes", MemoryBound()}};

    auto snap = std::make_shared<Snapshot>();
    snap->wall_utime = wall;
    {
      std::lock_guard<std::mutex> lock(snap_mu);
      snap->version = snapshot->version + 1;
    }
    j["version"] = snap->version;
    // Text from the bus (device names, faults, the rig file) need not be
    // UTF-8; a strict dump() throws on it and would end the process from
    // the server's ticker. Invalid bytes become U+FFFD (test/fuzz/dashboard).
    snap->json = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    // The plot bins completed since the previous snapshot, appended by hand:
    // thousands of numbers in %.6g rather than 17 digits each.
    snap->json.pop_back();
    snap->json += ",\"series\":";
    snap->json += SeriesJson(c.new_bins, options.bin_s, geometry);
    snap->json.push_back('}');
    {
      std::lock_guard<std::mutex> lock(snap_mu);
      snapshot = snap;
      published_geometry = geometry;
    }
    snap_cv.notify_all();
    return snap;
  }

  std::shared_ptr<const std::string> History() const {
    uint64_t version;
    std::optional<reduction::LoadCellGeometry> g;
    {
      std::lock_guard<std::mutex> lock(snap_mu);
      if (history != nullptr && history_version == snapshot->version) return history;
      version = snapshot->version;
      g = published_geometry;
    }
    std::vector<Bin> all;
    {
      std::lock_guard<std::mutex> lock(mu);
      all.reserve(bins.size());
      if (have_head) {
        const int64_t n = static_cast<int64_t>(bins.size());
        for (int64_t id = head_id - n + 1; id <= head_id - 2; ++id) {
          const Bin& b = bins[static_cast<size_t>(((id % n) + n) % n)];
          if (b.id == id) all.push_back(b);
        }
      }
    }
    auto h = std::make_shared<const std::string>(
        fmt::format("{{\"version\":{},\"window_s\":{},\"series\":{}}}", version, options.window_s,
                    SeriesJson(all, options.bin_s, g)));
    std::lock_guard<std::mutex> lock(snap_mu);
    history = h;
    history_version = version;
    return h;
  }

  size_t MemoryBound() const {
    // Plot bins, the windows that can be alive at once (one REST kept, one
    // REST or MEASURE open, up to four closing, one being reduced), the
    // capped tables and texts.
    const PhaseWindow probe(options.max_window_samples);
    return bins.size() * sizeof(Bin) * 2 + 7 * probe.ApproxBytes() + options.max_channels * 256 +
           options.max_devices * 512 +
           options.max_configs * options.max_points * sizeof(LivePoint) +
           2 * options.max_text_bytes;
  }
};

DashboardState::DashboardState(DashboardOptions options)
    : impl_(std::make_unique<Impl>(options)), options_(options) {}
DashboardState::~DashboardState() { Close(); }

void DashboardState::OnEncoded(std::string_view channel, const void* data, size_t size,
                               int64_t receive_utime) {
  impl_->OnEncoded(channel, data, size, receive_utime);
}

#define SAMARA_DASHBOARD_ON_MESSAGE(Type)                                         \
  void DashboardState::OnMessage(std::string_view channel, const samara::Type& m, \
                                 int64_t receive_utime) {                         \
    impl_->OnTyped(channel, m, receive_utime);                                    \
  }
SAMARA_DASHBOARD_ON_MESSAGE(force_torque_t)
SAMARA_DASHBOARD_ON_MESSAGE(turntable_state_t)
SAMARA_DASHBOARD_ON_MESSAGE(power_t)
SAMARA_DASHBOARD_ON_MESSAGE(supply_state_t)
SAMARA_DASHBOARD_ON_MESSAGE(tachometer_t)
SAMARA_DASHBOARD_ON_MESSAGE(run_marker_t)
SAMARA_DASHBOARD_ON_MESSAGE(device_status_t)
SAMARA_DASHBOARD_ON_MESSAGE(session_info_t)
SAMARA_DASHBOARD_ON_MESSAGE(log_info_t)
SAMARA_DASHBOARD_ON_MESSAGE(turntable_command_t)
SAMARA_DASHBOARD_ON_MESSAGE(supply_command_t)
#undef SAMARA_DASHBOARD_ON_MESSAGE

void DashboardState::OnFeedOverflow(std::string_view channel, uint64_t messages) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  Channel& c = impl_->ChannelFor(channel, SourceOf(channel));
  c.overflows += messages;
  c.lost += messages;
  impl_->counters.feed_overflows += messages;
}

void DashboardState::SetCampaignStatus(const CampaignStatus& status) {
  std::lock_guard<std::mutex> lock(impl_->mu);
  impl_->campaign_status = status;
}

std::shared_ptr<const Snapshot> DashboardState::Update(int64_t wall_utime) {
  return impl_->Update(wall_utime);
}

std::shared_ptr<const Snapshot> DashboardState::Latest() const {
  std::lock_guard<std::mutex> lock(impl_->snap_mu);
  return impl_->snapshot;
}

std::shared_ptr<const Snapshot> DashboardState::WaitNewer(uint64_t version,
                                                          std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->snap_mu);
  impl_->snap_cv.wait_for(lock, timeout,
                          [&] { return impl_->closed || impl_->snapshot->version > version; });
  if (impl_->closed || impl_->snapshot->version <= version) return nullptr;
  return impl_->snapshot;
}

void DashboardState::Close() {
  {
    std::lock_guard<std::mutex> lock(impl_->snap_mu);
    impl_->closed = true;
  }
  impl_->snap_cv.notify_all();
}

std::shared_ptr<const std::string> DashboardState::HistoryJson() const { return impl_->History(); }

FeedCounters DashboardState::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->counters;
}

size_t DashboardState::MemoryBoundBytes() const { return impl_->MemoryBound(); }

}  // namespace samara::dashboard
