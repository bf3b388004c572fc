#include "lib/replay/recorded_run.h"

#include <lzma.h>

#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>

#include "lcmtypes/channels.h"
#include "lib/common/file_io.h"
#include "lib/logio/big_endian.h"
#include "lib/logio/lcm_decode.h"
#include "lib/logio/lcm_schema.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::replay {
namespace {

using reduction::Phase;
using reduction::PhaseMarker;

// Sequential reader for the marker layouts decoded by hand (legacy ones).
struct Cursor {
  const uint8_t* p;
  size_t n;
  size_t pos = 8;  // after the fingerprint
  bool ok = true;
  bool Need(size_t k) {
    ok = ok && pos + k <= n;
    return ok;
  }
  int64_t I64() { return Need(8) ? (pos += 8, logio::LoadBigI64(p + pos - 8)) : 0; }
  int32_t I32() { return Need(4) ? (pos += 4, static_cast<int32_t>(logio::LoadBigU32(p + pos - 4))) : 0; }
  int8_t I8() { return Need(1) ? static_cast<int8_t>(p[pos++]) : 0; }
  double F64() { return Need(8) ? (pos += 8, logio::LoadBigF64(p + pos - 8)) : 0.0; }
  std::string Str() {
    const int32_t len = I32();  // includes the terminating NUL
    if (!ok || len < 1 || !Need(static_cast<size_t>(len))) {
      ok = false;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p + pos), static_cast<size_t>(len - 1));
    pos += static_cast<size_t>(len);
    return s;
  }
};

// ---- Fast decoders: only the fields a reduction reads ----------------------
//
// Offsets after the 8-byte fingerprint follow the .lcm member order; the
// layouts are checked against lcm-gen's encoder once (LayoutsMatch()).

constexpr size_t kFtFixedBytes = 85;  // up to num_gauges
constexpr size_t kPrefetchSamples = 16;
constexpr size_t kTurntableBytes = 52;
constexpr size_t kPowerBytes = 44;
constexpr size_t kSupplyBytes = 58;
constexpr size_t kTachBytes = 32;

struct Fingerprints {
  uint64_t ft = static_cast<uint64_t>(samara::force_torque_t::getHash());
  uint64_t turntable = static_cast<uint64_t>(samara::turntable_state_t::getHash());
  uint64_t power = static_cast<uint64_t>(samara::power_t::getHash());
  uint64_t supply = static_cast<uint64_t>(samara::supply_state_t::getHash());
  uint64_t tach = static_cast<uint64_t>(samara::tachometer_t::getHash());
};
const Fingerprints& Fp() {
  static const Fingerprints fp;
  return fp;
}

bool FastFt(const uint8_t* d, size_t n, reduction::WrenchSample* s) {
  if (n < kFtFixedBytes || logio::LoadBigU64(d) != Fp().ft) return false;
  const int8_t gauges = static_cast<int8_t>(d[84]);
  if (gauges < 0 || n != kFtFixedBytes + 8 * static_cast<size_t>(gauges)) return false;
  s->utime = logio::LoadBigI64(d + 8);
  s->sequence = logio::LoadBigU32(d + 24);
  for (int a = 0; a < 6; ++a) s->wrench[a] = logio::LoadBigF64(d + 36 + 8 * a);
  return true;
}
bool FastTurntable(const uint8_t* d, size_t n, reduction::RateSample* s) {
  if (n != kTurntableBytes || logio::LoadBigU64(d) != Fp().turntable) return false;
  s->utime = logio::LoadBigI64(d + 8);
  s->rate_rad_per_s = logio::LoadBigF64(d + 32);
  s->commanded_rad_per_s = logio::LoadBigF64(d + 40);
  return true;
}
bool FastPower(const uint8_t* d, size_t n, reduction::PowerSample* s) {
  if (n != kPowerBytes || logio::LoadBigU64(d) != Fp().power) return false;
  s->utime = logio::LoadBigI64(d + 8);
  s->sequence = logio::LoadBigU32(d + 24);
  s->voltage_V = logio::LoadBigF64(d + 28);
  s->current_A = logio::LoadBigF64(d + 36);
  return true;
}
bool FastSupply(const uint8_t* d, size_t n, reduction::SupplySample* s) {
  if (n != kSupplyBytes || logio::LoadBigU64(d) != Fp().supply) return false;
  s->utime = logio::LoadBigI64(d + 8);
  s->channel = static_cast<int8_t>(d[24]);
  s->voltage_V = logio::LoadBigF64(d + 41);
  s->current_A = logio::LoadBigF64(d + 49);
  s->output_on = d[57] != 0;
  return true;
}
bool FastTach(const uint8_t* d, size_t n, reduction::ScalarSample* s) {
  if (n != kTachBytes || logio::LoadBigU64(d) != Fp().tach) return false;
  s->utime = logio::LoadBigI64(d + 8);
  s->value = logio::LoadBigF64(d + 24);
  return true;
}

// The same through lcm-gen's decoders: the reference, and the fallback
// should a type change under the fast path.
// Through logio::DecodeLcm, not m->decode(): lcm-gen's decoder throws (or
// worse) on a hostile string length, which a log another tool recorded may
// hold (found by test/fuzz/replay/fuzz_replay_log.cc).
template <typename Msg>
bool GenDecode(const uint8_t* d, size_t n, Msg* m) {
  return logio::DecodeLcm(*m, d, n) == static_cast<int>(n);
}
bool SlowFt(const uint8_t* d, size_t n, reduction::WrenchSample* s) {
  samara::force_torque_t m;
  if (!GenDecode(d, n, &m)) return false;
  *s = {m.utime,
        {m.force[0], m.force[1], m.force[2], m.torque[0], m.torque[1], m.torque[2]},
        static_cast<uint32_t>(m.sequence)};
  return true;
}
bool SlowTurntable(const uint8_t* d, size_t n, reduction::RateSample* s) {
  samara::turntable_state_t m;
  if (!GenDecode(d, n, &m)) return false;
  *s = {m.utime, m.rate_rad_per_s, m.commanded_rate_rad_per_s};
  return true;
}
bool SlowPower(const uint8_t* d, size_t n, reduction::PowerSample* s) {
  samara::power_t m;
  if (!GenDecode(d, n, &m)) return false;
  *s = {m.utime, m.voltage_V, m.current_A, static_cast<uint32_t>(m.sequence)};
  return true;
}
bool SlowSupply(const uint8_t* d, size_t n, reduction::SupplySample* s) {
  samara::supply_state_t m;
  if (!GenDecode(d, n, &m)) return false;
  *s = {m.utime, m.channel, m.measured_voltage_V, m.measured_current_A, m.output_on != 0};
  return true;
}
bool SlowTach(const uint8_t* d, size_t n, reduction::ScalarSample* s) {
  samara::tachometer_t m;
  if (!GenDecode(d, n, &m)) return false;
  *s = {m.utime, m.omega_rad_per_s};
  return true;
}

template <typename Msg>
std::vector<uint8_t> Encode(const Msg& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// Distinct values in every field, encoded by lcm-gen, must come back
// through the fast decoders exactly.
struct Layouts {
  bool ft = false, turntable = false, power = false, supply = false, tach = false;
};
Layouts CheckLayouts() {
  Layouts ok;
  {
    samara::force_torque_t m{};
    m.utime = 0x0102030405060708;
    m.receive_utime = 11;
    m.sequence = static_cast<int32_t>(0xF0000001u);
    m.ft_sequence = 13;
    m.status = 14;
    for (int a = 0; a < 3; ++a) {
      m.force[a] = 1.5 + a;
      m.torque[a] = -0.25 - a;
    }
    m.num_gauges = 2;
    m.gauge_volts = {7.0, 8.0};
    auto b = Encode(m);
    reduction::WrenchSample s;
    ok.ft = FastFt(b.data(), b.size(), &s) && s.utime == m.utime && s.sequence == 0xF0000001u &&
            s.wrench == reduction::Wrench{1.5, 2.5, 3.5, -0.25, -1.25, -2.25};
  }
  {
    samara::turntable_state_t m{};
    m.utime = 21;
    m.receive_utime = 22;
    m.angle_rad = 23.5;
    m.rate_rad_per_s = 24.25;
    m.commanded_rate_rad_per_s = 25.5;
    m.fault_flags = 26;
    auto b = Encode(m);
    reduction::RateSample s;
    ok.turntable = FastTurntable(b.data(), b.size(), &s) && s.utime == 21 &&
                   s.rate_rad_per_s == 24.25 && s.commanded_rad_per_s == 25.5;
  }
  {
    samara::power_t m{};
    m.utime = 31;
    m.receive_utime = 32;
    m.sequence = 33;
    m.voltage_V = 34.5;
    m.current_A = 35.25;
    auto b = Encode(m);
    reduction::PowerSample s;
    ok.power = FastPower(b.data(), b.size(), &s) && s.utime == 31 && s.sequence == 33 &&
               s.voltage_V == 34.5 && s.current_A == 35.25;
  }
  {
    samara::supply_state_t m{};
    m.utime = 41;
    m.receive_utime = 42;
    m.channel = 2;
    m.set_voltage_V = 43.5;
    m.set_current_A = 44.5;
    m.measured_voltage_V = 45.25;
    m.measured_current_A = 46.75;
    m.output_on = 1;
    auto b = Encode(m);
    reduction::SupplySample s;
    ok.supply = FastSupply(b.data(), b.size(), &s) && s.utime == 41 && s.channel == 2 &&
                s.voltage_V == 45.25 && s.current_A == 46.75 && s.output_on;
  }
  {
    samara::tachometer_t m{};
    m.utime = 51;
    m.receive_utime = 52;
    m.omega_rad_per_s = 53.5;
    auto b = Encode(m);
    reduction::ScalarSample s;
    ok.tach = FastTach(b.data(), b.size(), &s) && s.utime == 51 && s.value == 53.5;
  }
  return ok;
}
const Layouts& LayoutsMatch() {
  static const Layouts layouts = CheckLayouts();
  return layouts;
}

// ---- Run markers, current and legacy layouts -------------------------------

// run_marker_t as logs recorded before `kind` (v1) and before session and
// plan fields (v0) hold it; only the fingerprint is computed from these.
constexpr char kMarkerV0[] = R"(package samara;
struct run_marker_t {
  int64_t utime; int64_t receive_utime; int32_t step; string config; string wing;
  double beta_deg; double setpoint_rate_rad_per_s; double setpoint_voltage_V; int8_t phase;
})";
constexpr char kMarkerV1[] = R"(package samara;
struct run_marker_t {
  int64_t utime; int64_t receive_utime; int32_t step; string config; string wing;
  double beta_deg; double setpoint_rate_rad_per_s; double setpoint_voltage_V; int8_t phase;
  int64_t session_id; double planned_duration_s; int32_t planned_steps;
})";
// With `kind`, before the settle fields (settled, settle_time_s): every
// field a reduction uses, so not "legacy" for the report.
constexpr char kMarkerV2[] = R"(package samara;
struct run_marker_t {
  int64_t utime; int64_t receive_utime; int32_t step; string kind; string config; string wing;
  double beta_deg; double setpoint_rate_rad_per_s; double setpoint_voltage_V; int8_t phase;
  int64_t session_id; double planned_duration_s; int32_t planned_steps;
})";

uint64_t FingerprintOf(const char* source) {
  auto parsed = logio::ParseLcmSource(source, "legacy run_marker_t");
  logio::LcmTypeRegistry registry;
  if (!parsed.ok() || !registry.Add(*parsed).ok()) return 0;
  return registry.Fingerprint("samara.run_marker_t");
}
struct LegacyFingerprints {
  uint64_t v0 = FingerprintOf(kMarkerV0);
  uint64_t v1 = FingerprintOf(kMarkerV1);
  uint64_t v2 = FingerprintOf(kMarkerV2);
};
const LegacyFingerprints& Legacy() {
  static const LegacyFingerprints fp;
  return fp;
}

constexpr int kMaxPlannedSteps = 1'000'000;
constexpr double kMaxPlannedDurationS = 1e6;

// 0: not a marker; 1: current layout; 2: legacy.
int DecodeMarker(const uint8_t* d, size_t n, PhaseMarker* out) {
  samara::run_marker_t m;
  int8_t phase = -1;
  int layout = 0;
  if (GenDecode(d, n, &m)) {
    out->utime = m.utime;
    out->step = m.step;
    out->kind = m.kind;
    out->config = m.config;
    out->wing = m.wing;
    out->beta_deg = m.beta_deg;
    out->setpoint_rate_rad_per_s = m.setpoint_rate_rad_per_s;
    out->setpoint_voltage_V = m.setpoint_voltage_V;
    out->session_id = m.session_id;
    out->planned_duration_s = m.planned_duration_s;
    out->planned_steps = m.planned_steps;
    phase = m.phase;
    layout = 1;
  } else if (n >= 8 && logio::LoadBigU64(d) == Legacy().v2) {
    Cursor c{d, n};
    out->utime = c.I64();
    c.I64();  // receive_utime
    out->step = c.I32();
    out->kind = c.Str();
    out->config = c.Str();
    out->wing = c.Str();
    out->beta_deg = c.F64();
    out->setpoint_rate_rad_per_s = c.F64();
    out->setpoint_voltage_V = c.F64();
    phase = c.I8();
    out->session_id = c.I64();
    out->planned_duration_s = c.F64();
    out->planned_steps = c.I32();
    if (!c.ok || c.pos != n) return 0;
    layout = 1;
  } else if (n >= 8 && (logio::LoadBigU64(d) == Legacy().v0 || logio::LoadBigU64(d) == Legacy().v1)) {
    const bool v1 = logio::LoadBigU64(d) == Legacy().v1;
    Cursor c{d, n};
    out->utime = c.I64();
    c.I64();  // receive_utime
    out->step = c.I32();
    out->config = c.Str();
    out->wing = c.Str();
    out->beta_deg = c.F64();
    out->setpoint_rate_rad_per_s = c.F64();
    out->setpoint_voltage_V = c.F64();
    phase = c.I8();
    if (v1) {
      out->session_id = c.I64();
      out->planned_duration_s = c.F64();
      out->planned_steps = c.I32();
    }
    if (!c.ok || c.pos != n) return 0;
    layout = 2;
  }
  if (layout == 0 || phase < 0 || phase > 3) return 0;
  out->phase = static_cast<Phase>(phase);
  return layout;
}

// A plan field no schedule can hold (a publisher that left it unset) is
// unknown, never a billion missing steps.
bool SanitizePlan(PhaseMarker* m) {
  bool sane = true;
  if (m->planned_steps < 0 || m->planned_steps > kMaxPlannedSteps) {
    m->planned_steps = 0;
    sane = false;
  }
  const double d = m->planned_duration_s;
  if (!std::isnan(d) && !(d >= 0.0 && d <= kMaxPlannedDurationS)) {
    m->planned_duration_s = std::numeric_limits<double>::quiet_NaN();
    sane = false;
  }
  return sane;
}

// Position of a marker in the schedule of one run: strictly increasing
// for one source (REST −1, then SETTLE k, MEASURE k per step, REST and DONE
// at the end).
int64_t ScheduleKey(const PhaseMarker& m) {
  const int64_t k = m.step;
  switch (m.phase) {
    case Phase::kRest:
      return m.step < 0 ? -1 : 3 * k + 2;
    case Phase::kSettle:
      return 3 * k;
    case Phase::kMeasure:
      return 3 * k + 1;
    case Phase::kDone:
      return 3 * k + 3;
  }
  return 0;
}

// ---- The collector -----------------------------------------------------------

// The load-cell series is written once, front to back, and is most of the
// memory a reduction touches: on transparent huge pages (where the kernel
// offers them on request) a 17 MB log's 9 MB of samples fault in 5 pages,
// not 2 300 — measured 1.4 ms against 7.7 ms, the largest single cost of a
// cold `samara reduce`.
template <typename T>
void ReserveOnHugePages(std::vector<T>* v, size_t n) {
  v->reserve(n);
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(v->data());
  const uintptr_t end = begin + v->capacity() * sizeof(T);
  const uintptr_t from = (begin + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t to = end & ~(kHuge - 1);
  if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE);
}

enum class Chan {
  kFt,
  kTurntable,
  kPower,
  kSupply,
  kTach,
  kMarker,
  kSession,
  kLogInfo,
  kNotNeeded,
  kForeign
};

Chan Classify(std::string_view c) {
  if (c == channels::kForceTorque) return Chan::kFt;
  if (c == channels::kTurntableState) return Chan::kTurntable;
  if (c == channels::kPower) return Chan::kPower;
  if (c == channels::kSupplyState) return Chan::kSupply;
  if (c == channels::kTachometer) return Chan::kTach;
  if (c == channels::kRunMarker) return Chan::kMarker;
  if (c == channels::kSession) return Chan::kSession;
  if (c == channels::kLogInfo) return Chan::kLogInfo;
  if (c == channels::kTurntableCommand || c == channels::kSupplyCommand ||
      c == channels::kDeviceStatus || c == "LCM_SELF_TEST") {
    return Chan::kNotNeeded;
  }
  return Chan::kForeign;
}

const char* TypeOf(Chan c) {
  switch (c) {
    case Chan::kFt:
      return "samara.force_torque_t";
    case Chan::kTurntable:
      return "samara.turntable_state_t";
    case Chan::kPower:
      return "samara.power_t";
    case Chan::kSupply:
      return "samara.supply_state_t";
    case Chan::kTach:
      return "samara.tachometer_t";
    case Chan::kMarker:
      return "samara.run_marker_t";
    case Chan::kSession:
      return "samara.session_info_t";
    case Chan::kLogInfo:
      return "samara.log_info_t";
    default:
      return "";
  }
}

struct Positions {
  size_t wrench = 0, rate = 0, power = 0, supply = 0, tach = 0;
};

struct MarkerAt {
  PhaseMarker marker;
  uint64_t event = 0;
  Positions pos;
  bool legacy = false;
};

class Collector {
 public:
  explicit Collector(uint64_t size_hint) {
    // An F/T event is 122 bytes on disk: reserving for a log of only those
    // costs address space, not memory, and saves the regrowth copies.
    if (size_hint > 0) ReserveOnHugePages(&all_.wrench, size_hint / 122 + 16);
  }

  void Event(const logio::LogEventView& e, uint64_t index) {
    const size_t c = ChannelIndex(e.channel);
    ChannelCount& count = log_.channels[c];
    ++count.events;
    count.bytes += e.size;
    bool ok = true;
    const Layouts& fast = fast_;
    switch (kinds_[c]) {
      case Chan::kFt:
        ok = Take<FastFt, SlowFt>(e, fast.ft, &all_.wrench, 0);
        break;
      case Chan::kTurntable:
        ok = Take<FastTurntable, SlowTurntable>(e, fast.turntable, &all_.rate, 1);
        break;
      case Chan::kPower:
        ok = Take<FastPower, SlowPower>(e, fast.power, &all_.power, 2);
        break;
      case Chan::kSupply:
        ok = Take<FastSupply, SlowSupply>(e, fast.supply, &all_.supply, 3);
        break;
      case Chan::kTach:
        ok = Take<FastTach, SlowTach>(e, fast.tach, &all_.tach, 4);
        break;
      case Chan::kMarker: {
        MarkerAt m;
        const int layout = DecodeMarker(e.data, e.size, &m.marker);
        ok = layout != 0;
        if (ok) {
          if (!SanitizePlan(&m.marker)) ++implausible_plans_;
          m.event = index;
          m.legacy = layout == 2;
          m.pos = {all_.wrench.size(), all_.rate.size(), all_.power.size(), all_.supply.size(),
                   all_.tach.size()};
          if (m.marker.session_id != 0) Touch(m.marker.session_id, index);
          markers_.push_back(std::move(m));
        }
        break;
      }
      case Chan::kSession: {
        samara::session_info_t m;
        ok = GenDecode(e.data, e.size, &m);
        if (ok) {
          SessionInfo& s = Touch(m.session_id, index);
          s.announced = true;
          ++s.messages;
          s.software_version = m.software_version;
          s.hostname = m.hostname;
          s.pid = m.pid;
          s.command = m.command;
          s.rig_name = m.rig_name;
          s.rig_file_name = m.rig_file_name;
          s.rig_file_toml = m.rig_file_toml;
          s.plan_file_name = m.plan_file_name;
          s.plan_toml = m.plan_toml;
          session_info_events_.push_back({index, m.session_id});
        }
        break;
      }
      case Chan::kLogInfo: {
        samara::log_info_t m;
        ok = GenDecode(e.data, e.size, &m);
        if (ok && !log_.log_info) {
          log_.log_info = LogInfo{m.software_version, m.hostname,      m.lcm_url,
                                  m.channel_regex,    m.rig_file_name, m.rig_file_toml};
        }
        break;
      }
      case Chan::kNotNeeded:
      case Chan::kForeign:
        break;
    }
    if (!ok) ++count.undecodable;
  }

  Result<RecordedLog> Finish(const std::string& name, const logio::ReadStats& stats);

 private:
  // Channel names are short and few: compare the length and two 8-byte
  // words (the whole name up to 16 bytes) before memcmp, once per event.
  static bool SameName(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    if (a.size() >= 8) {
      uint64_t x, y;
      std::memcpy(&x, a.data(), 8);
      std::memcpy(&y, b.data(), 8);
      if (x != y) return false;
      std::memcpy(&x, a.data() + a.size() - 8, 8);
      std::memcpy(&y, b.data() + b.size() - 8, 8);
      if (x != y) return false;
      if (a.size() <= 16) return true;
    }
    return std::memcmp(a.data(), b.data(), a.size()) == 0;
  }

  size_t ChannelIndex(std::string_view channel) {
    if (last_ < log_.channels.size() && SameName(log_.channels[last_].channel, channel))
      return last_;
    for (size_t i = 0; i < log_.channels.size(); ++i) {
      if (SameName(log_.channels[i].channel, channel)) return last_ = i;
    }
    ChannelCount c;
    c.channel = std::string(channel);
    const Chan kind = Classify(channel);
    c.use = kind == Chan::kForeign     ? ChannelCount::Use::kForeign
            : kind == Chan::kNotNeeded ? ChannelCount::Use::kNotNeeded
                                       : ChannelCount::Use::kRead;
    log_.channels.push_back(std::move(c));
    kinds_.push_back(kind);
    return last_ = log_.channels.size() - 1;
  }

  // Appends, noting whether the series is still in sample-time order (the
  // usual case: then no sort, and no pass over it to check).
  // One sample of a stream: the fixed layout's decoder when the log's
  // fingerprints allow it, lcm-gen's otherwise.
  // (The decoders are template arguments so the hot loop calls them directly.)
  template <auto DecodeFast, auto DecodeSlow, typename Sample>
  bool Take(const logio::LogEventView& e, bool fast_layout, std::vector<Sample>* series,
            int stream) {
    Sample s;
    const bool ok = fast_layout ? DecodeFast(e.data, e.size, &s) : DecodeSlow(e.data, e.size, &s);
    if (ok) Push(series, s, stream);
    return ok;
  }

  template <typename Sample>
  void Push(std::vector<Sample>* v, const Sample& s, int series) {
    if (!v->empty() && s.utime < v->back().utime) unsorted_[series] = true;
    // Claim the cache line a few samples ahead for writing (the series is
    // written front to back into fresh memory).
    if (v->size() + kPrefetchSamples < v->capacity())
      __builtin_prefetch(v->data() + v->size() + kPrefetchSamples, 1);
    v->push_back(s);
  }

  SessionInfo& Touch(int64_t id, uint64_t index) {
    auto [it, inserted] = session_index_.try_emplace(id, log_.sessions.size());
    if (inserted) {
      SessionInfo s;
      s.session_id = id;
      s.first_event = index;
      log_.sessions.push_back(s);
    }
    SessionInfo& s = log_.sessions[it->second];
    s.first_event = std::min(s.first_event, index);
    s.last_event = std::max(s.last_event, index);
    return s;
  }

  void DropForeignMarkers();
  Status CheckSessionsDoNotInterleave(const std::string& name) const;
  Status SplitRuns(const std::string& name, std::vector<std::vector<const MarkerAt*>>* runs);

  const Layouts fast_ = LayoutsMatch();
  RecordedLog log_;
  std::vector<Chan> kinds_;  // per channel of log_.channels
  size_t last_ = 0;
  reduction::RunSeries all_;  // every sample, in log order
  std::vector<MarkerAt> markers_;
  std::map<int64_t, size_t> session_index_;
  std::vector<std::pair<uint64_t, int64_t>> session_info_events_;  // (event, session)
  uint64_t implausible_plans_ = 0;
  bool unsorted_[5] = {false, false, false, false, false};  // wrench, rate, power, supply, tach
};

std::string Hex(int64_t id) { return fmt::format("{:016x}", static_cast<uint64_t>(id)); }

// Run markers naming a session that never announced itself on
// SAMARA_SESSION, inside an announced session's span: a foreign publisher's
// (LCM names no sender; a rig always announces its session), never the
// rig's schedule. They are left out and said so; the samples, which carry
// no session, stay the rig's. A second announced session is another rig:
// CheckSessionsDoNotInterleave refuses the log.
void Collector::DropForeignMarkers() {
  std::vector<const SessionInfo*> announced;
  for (const SessionInfo& s : log_.sessions)
    if (s.announced) announced.push_back(&s);
  if (announced.empty()) return;
  std::map<int64_t, uint64_t> dropped;
  auto inside = [&](uint64_t event) {
    for (const SessionInfo* s : announced)
      if (event >= s->first_event && event <= s->last_event) return true;
    return false;
  };
  for (const SessionInfo& s : log_.sessions) {
    if (s.announced) continue;
    if (inside(s.first_event) || inside(s.last_event)) dropped[s.session_id] = 0;
  }
  if (dropped.empty()) return;
  std::vector<MarkerAt> kept;
  for (MarkerAt& m : markers_) {
    auto it = dropped.find(m.marker.session_id);
    if (it != dropped.end()) {
      ++it->second;
      continue;
    }
    kept.push_back(std::move(m));
  }
  markers_ = std::move(kept);
  std::vector<SessionInfo> sessions;
  for (SessionInfo& s : log_.sessions)
    if (!dropped.count(s.session_id)) sessions.push_back(std::move(s));
  log_.sessions = std::move(sessions);
  session_index_.clear();
  for (size_t i = 0; i < log_.sessions.size(); ++i) session_index_[log_.sessions[i].session_id] = i;
  for (const auto& [id, n] : dropped) {
    log_.notes.push_back(fmt::format(
        "{} run marker{} of session {}, which never announced itself, ignored: a foreign "
        "publisher's, inside the rig session's span",
        n, n == 1 ? "" : "s", Hex(id)));
  }
}

Status Collector::CheckSessionsDoNotInterleave(const std::string& name) const {
  std::vector<const SessionInfo*> by_start;
  for (const SessionInfo& s : log_.sessions) by_start.push_back(&s);
  std::sort(by_start.begin(), by_start.end(), [](const SessionInfo* a, const SessionInfo* b) {
    return a->first_event < b->first_event;
  });
  const SessionInfo* reaching = nullptr;  // the earlier session that reaches furthest
  for (const SessionInfo* s : by_start) {
    if (reaching != nullptr && s->first_event < reaching->last_event) {
      return FailedPreconditionError(fmt::format(
          "{}: two sources published at once on the URL this log recorded: {} and {} (their "
          "messages interleave from event {} to {}); a reduction would mix two rigs' data — record "
          "each rig on a URL of its own",
          name, DescribeSession(*reaching), DescribeSession(*s), s->first_event,
          std::min(s->last_event, reaching->last_event)));
    }
    if (reaching == nullptr || s->last_event > reaching->last_event) reaching = s;
  }
  // Markers without a session id inside a session's span are a second,
  // unknown source beside it.
  for (const MarkerAt& m : markers_) {
    if (m.marker.session_id != 0) continue;
    for (const SessionInfo& s : log_.sessions) {
      if (m.event > s.first_event && m.event < s.last_event) {
        return FailedPreconditionError(fmt::format(
            "{}: run markers without a session id (step {} {} at event {}) interleave with {}: two "
            "sources published run markers on this URL — record each rig on a URL of its own",
            name, m.marker.step, reduction::PhaseName(m.marker.phase), m.event,
            DescribeSession(s)));
      }
    }
  }
  return Status::Ok();
}

Status Collector::SplitRuns(const std::string& name,
                            std::vector<std::vector<const MarkerAt*>>* runs) {
  int64_t last_key = 0;
  const MarkerAt* last = nullptr;
  auto same = [](const PhaseMarker& a, const PhaseMarker& b) {
    return a.utime == b.utime && a.step == b.step && a.phase == b.phase && a.config == b.config &&
           a.session_id == b.session_id;
  };
  for (const MarkerAt& m : markers_) {
    if (last != nullptr && same(last->marker, m.marker)) {
      ++log_.duplicate_markers;  // the same marker logged twice
      continue;
    }
    const int64_t key = ScheduleKey(m.marker);
    const bool new_run = last == nullptr || (m.marker.phase == Phase::kRest && m.marker.step < 0) ||
                         m.marker.session_id != last->marker.session_id;
    if (!new_run && key <= last_key) {
      const PhaseMarker& a = last->marker;
      const PhaseMarker& b = m.marker;
      const std::string who = b.session_id != 0 ? "session " + Hex(b.session_id)
                                                : std::string("markers without a session id");
      return FailedPreconditionError(fmt::format(
          "{}: run markers from two sources interleave ({}): step {} {} at event {} (t = {:.3f} s) "
          "follows step {} {} at event {} (t = {:.3f} s), which one schedule never does — two rigs "
          "published the same steps on this URL; record each rig on a URL of its own",
          name, who, b.step, reduction::PhaseName(b.phase), m.event, b.utime * 1e-6, a.step,
          reduction::PhaseName(a.phase), last->event, a.utime * 1e-6));
    }
    if (new_run) runs->emplace_back();
    runs->back().push_back(&m);
    last = &m;
    last_key = key;
  }
  return Status::Ok();
}

// Sorts unless the whole series was seen in order (then so is any slice).
template <typename Sample>
void SortByTime(std::vector<Sample>* s, bool maybe_unsorted = true) {
  auto by_time = [](const Sample& a, const Sample& b) { return a.utime < b.utime; };
  if (maybe_unsorted && !std::is_sorted(s->begin(), s->end(), by_time)) {
    std::stable_sort(s->begin(), s->end(), by_time);
  }
}

template <typename Sample>
std::vector<Sample> Slice(std::vector<Sample>* all, size_t from, size_t to, bool whole) {
  if (whole) return std::move(*all);
  return std::vector<Sample>(all->begin() + static_cast<std::ptrdiff_t>(from),
                             all->begin() + static_cast<std::ptrdiff_t>(to));
}

Result<RecordedLog> Collector::Finish(const std::string& name, const logio::ReadStats& stats) {
  log_.path = name;
  log_.read = stats;
  DropForeignMarkers();
  SAMARA_RETURN_IF_ERROR(CheckSessionsDoNotInterleave(name));
  std::vector<std::vector<const MarkerAt*>> groups;
  SAMARA_RETURN_IF_ERROR(SplitRuns(name, &groups));

  if (groups.empty()) {
    RecordedRun run;
    run.series = std::move(all_);
    if (log_.log_info) {
      run.rig_toml = log_.log_info->rig_file_toml;
      run.rig_source = "log_info_t";
    }
    log_.runs.push_back(std::move(run));
  }
  for (size_t r = 0; r < groups.size(); ++r) {
    const MarkerAt& first = *groups[r].front();
    const bool only = groups.size() == 1;
    const Positions from = r == 0 ? Positions{} : first.pos;
    const Positions to = r + 1 < groups.size()
                             ? groups[r + 1].front()->pos
                             : Positions{all_.wrench.size(), all_.rate.size(), all_.power.size(),
                                         all_.supply.size(), all_.tach.size()};
    RecordedRun run;
    run.series.wrench = Slice(&all_.wrench, from.wrench, to.wrench, only);
    run.series.rate = Slice(&all_.rate, from.rate, to.rate, only);
    run.series.power = Slice(&all_.power, from.power, to.power, only);
    run.series.supply = Slice(&all_.supply, from.supply, to.supply, only);
    run.series.tach = Slice(&all_.tach, from.tach, to.tach, only);
    for (const MarkerAt* m : groups[r]) {
      run.series.markers.push_back(m->marker);
      run.legacy_markers = run.legacy_markers || m->legacy;
      if (run.kind.empty()) run.kind = m->marker.kind;
    }
    run.first_event = first.event;
    run.session_id = first.marker.session_id;
    run.config = first.marker.config;
    SortByTime(&run.series.markers);
    SortByTime(&run.series.wrench, unsorted_[0]);
    SortByTime(&run.series.rate, unsorted_[1]);
    SortByTime(&run.series.power, unsorted_[2]);
    SortByTime(&run.series.supply, unsorted_[3]);
    SortByTime(&run.series.tach, unsorted_[4]);

    // The rig file: the run's own session, else the session announced last
    // before the run, else what `samara log` recorded.
    if (run.session_id != 0) {
      auto it = session_index_.find(run.session_id);
      if (it != session_index_.end() && log_.sessions[it->second].announced) {
        run.session = static_cast<int>(it->second);
      }
    } else {
      for (const auto& [event, id] : session_info_events_) {
        if (event > first.event && run.session >= 0) break;
        run.session = static_cast<int>(session_index_.at(id));
      }
    }
    if (run.session >= 0 && !log_.sessions[run.session].rig_file_toml.empty()) {
      const SessionInfo& s = log_.sessions[run.session];
      run.rig_toml = s.rig_file_toml;
      run.rig_source = fmt::format("session_info_t of session {} ({})", Hex(s.session_id),
                                   s.rig_file_name.empty() ? s.rig_name : s.rig_file_name);
      run.plan_toml = s.plan_toml;
    } else if (log_.log_info && !log_.log_info->rig_file_toml.empty()) {
      run.rig_toml = log_.log_info->rig_file_toml;
      run.rig_source = fmt::format("log_info_t ({})", log_.log_info->rig_file_name);
    }
    log_.runs.push_back(std::move(run));
  }

  // What was skipped, and why.
  for (const ChannelCount& c : log_.channels) {
    if (c.use == ChannelCount::Use::kForeign) {
      log_.notes.push_back(fmt::format("skipped {} events on channel '{}': not a samara channel",
                                       c.events, c.channel));
    }
    if (c.undecodable > 0) {
      log_.notes.push_back(fmt::format("skipped {} of {} events on {}: they do not decode as {}",
                                       c.undecodable, c.events, c.channel,
                                       TypeOf(kinds_[&c - log_.channels.data()])));
    }
  }
  if (implausible_plans_ > 0) {
    log_.notes.push_back(
        fmt::format("{} run markers carry a planned duration or step count no schedule can have "
                    "(taken as unknown)",
                    implausible_plans_));
  }
  if (log_.duplicate_markers > 0) {
    log_.notes.push_back(
        fmt::format("dropped {} run markers logged twice", log_.duplicate_markers));
  }
  for (const std::string& w : stats.warnings) log_.notes.push_back(w);
  if (stats.corrupt_events > stats.warnings.size()) {
    log_.notes.push_back(fmt::format("{} corrupt stretches in all ({} bytes) skipped",
                                     stats.corrupt_events, stats.skipped_bytes));
  }
  return std::move(log_);
}

}  // namespace

std::string DescribeSession(const SessionInfo& s) {
  if (!s.announced)
    return fmt::format("session {} (named by its run markers only)", Hex(s.session_id));
  return fmt::format("session {} (samara {} of rig '{}' on host {}, pid {})", Hex(s.session_id),
                     s.command.empty() ? "?" : s.command, s.rig_name,
                     s.hostname.empty() ? "?" : s.hostname, s.pid);
}

uint64_t RecordedLog::undecodable() const {
  uint64_t n = 0;
  for (const ChannelCount& c : channels) n += c.undecodable;
  return n;
}

uint64_t RecordedLog::foreign_events() const {
  uint64_t n = 0;
  for (const ChannelCount& c : channels) {
    if (c.use == ChannelCount::Use::kForeign) n += c.events;
  }
  return n;
}

bool FastDecodersMatchLcmTypes() {
  const Layouts& l = LayoutsMatch();
  return l.ft && l.turntable && l.power && l.supply && l.tach;
}

Result<RecordedLog> ReadRecordedLog(logio::EventLogReader* reader) {
  Collector collector(0);
  logio::LogEventView e;
  for (uint64_t index = 0;; ++index) {
    Result<bool> more = reader->Next(&e);
    if (!more.ok()) return more.status();
    if (!*more) break;
    collector.Event(e, index);
  }
  return collector.Finish(reader->name(), reader->stats());
}

Result<std::string> ReadXzFile(const std::string& path, uint64_t memory_limit) {
  Result<std::string> packed = ReadFileToString(path);
  if (!packed.ok()) return packed.status();
  lzma_stream z = LZMA_STREAM_INIT;
  // The cap is on what the decoder allocates, which the file's header sets
  // (its dictionary size): a crafted header cannot make it allocate more.
  if (lzma_stream_decoder(&z, memory_limit, LZMA_CONCATENATED) != LZMA_OK)
    return InternalError(path + ": cannot start the xz decoder");
  std::string out;
  z.next_in = reinterpret_cast<const uint8_t*>(packed->data());
  z.avail_in = packed->size();
  lzma_ret ret = LZMA_OK;
  while (ret == LZMA_OK) {
    const size_t had = out.size();
    out.resize(had + std::max<size_t>(size_t{1} << 20, packed->size() * 2));
    z.next_out = reinterpret_cast<uint8_t*>(out.data() + had);
    z.avail_out = out.size() - had;
    ret = lzma_code(&z, z.avail_in == 0 ? LZMA_FINISH : LZMA_RUN);
    out.resize(out.size() - z.avail_out);
  }
  const uint64_t needed = ret == LZMA_MEMLIMIT_ERROR ? lzma_memusage(&z) : 0;
  lzma_end(&z);
  if (ret == LZMA_MEMLIMIT_ERROR) {
    return InvalidArgumentError(fmt::format(
        "{}: refused: decompressing it needs {} MiB of memory, more than the {} MiB cap (xz "
        "files written by samara and by xz's presets need at most 65 MiB)",
        path, (needed + (1u << 20) - 1) >> 20, memory_limit >> 20));
  }
  if (ret != LZMA_STREAM_END) {
    return InvalidArgumentError(fmt::format(
        "{}: not a complete xz stream ({}); decompress what is there with `xz -dc` and replay "
        "that",
        path, ret == LZMA_FORMAT_ERROR ? "not xz data" : "cut short or corrupt"));
  }
  return out;
}

Result<RecordedLog> ReadRecordedLog(const std::string& path) {
  if (path.size() > 3 && path.compare(path.size() - 3, 3, ".xz") == 0) {
    Result<std::string> data = ReadXzFile(path);
    if (!data.ok()) return data.status();
    if (!data->empty() && (data->size() < 4 || static_cast<uint8_t>((*data)[0]) != 0xED ||
                           static_cast<uint8_t>((*data)[1]) != 0xA1 ||
                           static_cast<uint8_t>((*data)[2]) != 0xDA ||
                           static_cast<uint8_t>((*data)[3]) != 0x01)) {
      return InvalidArgumentError(
          path + ": not an LCM event log (it does not start with an event's sync word)");
    }
    std::FILE* f = data->empty() ? std::tmpfile() : ::fmemopen(data->data(), data->size(), "rb");
    if (f == nullptr) return InternalError(path + ": cannot read the decompressed log");
    auto reader = logio::EventLogReader::FromStream(f, path);
    Result<RecordedLog> log = ReadRecordedLog(reader.get());
    reader.reset();
    std::fclose(f);
    if (log.ok()) log->bytes = data->size();
    return log;
  }
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return InvalidArgumentError(path + ": is a directory, not an LCM event log");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return NotFoundError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  }
  if (st.st_size > 0 && !logio::LooksLikeEventLog(path)) {
    return InvalidArgumentError(
        path + ": not an LCM event log (it does not start with an event's sync word)");
  }
  auto reader = logio::EventLogReader::Open(path);
  if (!reader.ok()) return reader.status();
  Collector collector(static_cast<uint64_t>(st.st_size));
  logio::LogEventView e;
  for (uint64_t index = 0;; ++index) {
    Result<bool> more = (*reader)->Next(&e);
    if (!more.ok()) return more.status();
    if (!*more) break;
    collector.Event(e, index);
  }
  auto log = collector.Finish(path, (*reader)->stats());
  if (log.ok()) log->bytes = static_cast<uint64_t>(st.st_size);
  return log;
}

}  // namespace samara::replay
