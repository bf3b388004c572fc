// libFuzzer harness for the replay path (lib/replay): any bytes as an event
// log — one samara recorded, one Debian's lcm-logger recorded on another
// host (no log_info_t, foreign channels), or neither — read into runs and
// reduced to points, never a crash. What it accepts keeps the promises the
// identifications rely on: every event accounted for, and every point a
// reduction gives has finite means, SDs that are not negative and counts
// above zero (a NaN or 1e308 in a message is skipped, never averaged in).
#include <cmath>
#include <cstdio>
#include <cstdint>

#include "lib/logio/event_log.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::reduction::MeanAndSd;

void CheckMean(const MeanAndSd& m) {
  if (!m.ok()) return;  // an optional quantity nobody logged
  FUZZ_CHECK(std::isfinite(m.mean) && std::abs(m.mean) < 1e12);
  FUZZ_CHECK(std::isfinite(m.sd) && m.sd >= 0.0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  std::FILE* f = fmemopen(const_cast<uint8_t*>(data), size, "rb");
  if (f == nullptr) return 0;
  auto reader = samara::logio::EventLogReader::FromStream(f, "fuzz.lcm");
  samara::Result<samara::replay::RecordedLog> log = samara::replay::ReadRecordedLog(reader.get());
  if (!log.ok()) {
    FUZZ_CHECK(!log.status().message().empty());
    std::fclose(f);
    return 0;
  }
  uint64_t events = 0;
  for (const auto& c : log->channels) {
    FUZZ_CHECK(c.undecodable <= c.events);
    events += c.events;
  }
  FUZZ_CHECK(events == log->read.events);
  auto reduced = samara::replay::ReduceRecordedLog(*log);
  if (reduced.ok()) {
    for (const auto& run : reduced->runs) {
      for (const auto& p : run.wing.points) {
        CheckMean(p.omega_rad_per_s);
        CheckMean(p.thrust_N);
        CheckMean(p.torque_Nm);
      }
      for (const auto& p : run.tare.points) {
        CheckMean(p.omega_rad_per_s);
        CheckMean(p.torque_Nm);
      }
      for (const auto& p : run.motor.points) {
        CheckMean(p.u_m_V);
        CheckMean(p.current_A);
        CheckMean(p.omega_rad_per_s);
      }
      for (const auto& p : run.prop.points) {
        CheckMean(p.u_m_V);
        CheckMean(p.torque_Nm);
        CheckMean(p.thrust_N);
        FUZZ_CHECK(std::isfinite(p.v_s_m_per_s));
      }
      for (const auto& t : run.hil.points) {
        CheckMean(t.power_W);
        CheckMean(t.voltage_V);
        CheckMean(t.current_A);
        FUZZ_CHECK(std::isfinite(t.duration_s) && t.duration_s >= 0.0);
      }
    }
  } else {
    FUZZ_CHECK(!reduced.status().message().empty());
  }
  std::fclose(f);
  return 0;
}
