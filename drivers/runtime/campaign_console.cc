#include "drivers/runtime/campaign_console.h"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>

namespace samara::runtime {

using Clock = std::chrono::steady_clock;

namespace {

const char* PhaseName(int8_t phase) {
  switch (phase) {
    case samara::run_marker_t::PHASE_REST:
      return "rest";
    case samara::run_marker_t::PHASE_SETTLE:
      return "settle";
    case samara::run_marker_t::PHASE_MEASURE:
      return "measure";
    case samara::run_marker_t::PHASE_DONE:
      return "done";
  }
  return "start";
}

std::string StepText(const LiveReadings& l) {
  if (l.stopping) return "safe stop";
  if (l.phase < 0) return "starting";
  if (l.step < 0)
    return fmt::format("first rest {:.0f}/{:.0f} s", l.phase_elapsed_s, l.phase_planned_s);
  if (l.step >= l.planned_steps) {
    return fmt::format("{} {:.0f}/{:.0f} s",
                       l.phase == samara::run_marker_t::PHASE_SETTLE ? "spin-down" : "last rest",
                       l.phase_elapsed_s, l.phase_planned_s);
  }
  return fmt::format("step {}/{} {} {:.0f}/{:.0f} s", l.step + 1, l.planned_steps,
                     PhaseName(l.phase), l.phase_elapsed_s, l.phase_planned_s);
}

}  // namespace

std::string FormatProgress(const CampaignProgress& p) {
  const LiveReadings& l = p.live;
  std::string s = fmt::format("run {}/{} {} | {} | {} elapsed, ETA {} | ", p.run, p.runs,
                              p.planned != nullptr ? p.planned->config : "", StepText(l),
                              FormatDuration(p.elapsed_wall_s), FormatDuration(p.eta_wall_s));
  s += std::isfinite(l.rate_rad_per_s) ? fmt::format("Ω {:6.2f} rad/s", l.rate_rad_per_s)
                                       : "Ω — rad/s";
  if (l.have_wrench) {
    s += fmt::format("  F {:+.3f} {:+.3f} {:+.3f} N  τz {:+.2e} N·m", l.force_N[0], l.force_N[1],
                     l.force_N[2], l.torque_Nm[2]);
  }
  s += std::isfinite(l.power_W) ? fmt::format("  P {:.2f} W", l.power_W) : "  P — W";
  return s;
}

void TerminalConsole::Line(const std::string& text) {
  line_.Erase();
  std::fprintf(o_.out, "%s\n", text.c_str());
  std::fflush(o_.out);
}

bool TerminalConsole::Prompt(const campaign::PlannedRun& run, const std::string& text, int i, int n,
                             const std::atomic<bool>* stop) {
  if (o_.assume_yes) {
    Line(fmt::format("run {}/{} {}: {} (answered by --yes)", i, n, run.config, text));
    return true;
  }
  line_.Erase();
  std::fprintf(o_.out,
               "\n>>> run %d/%d %s: %s\n    Press Enter when done, or type q and Enter to stop the "
               "campaign: ",
               i, n, run.config.c_str(), text.c_str());
  std::fflush(o_.out);
  std::string answer;
  for (;;) {
    if (stop != nullptr && stop->load()) {
      std::fputs("\n", o_.out);
      return false;
    }
    pollfd p{o_.input_fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) continue;
    char c = 0;
    const ssize_t got = ::read(o_.input_fd, &c, 1);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {  // the terminal went away: nobody can confirm
      std::fputs("\n", o_.out);
      return false;
    }
    if (c == '\n') break;
    answer.push_back(c);
  }
  const bool stop_asked = answer == "q" || answer == "quit" || answer == "stop";
  if (stop_asked) Line("stopping the campaign at the operator's request");
  return !stop_asked;
}

void TerminalConsole::OnRunStart(const CampaignProgress& p) {
  run_ = p.run;
  runs_ = p.runs;
  const campaign::PlannedRun& r = *p.planned;
  std::string what = r.kind;
  if (!r.wing.empty()) what += " " + r.wing;
  if (std::isfinite(r.beta_deg)) what += fmt::format(" at {:g}°", r.beta_deg);
  Line(fmt::format("run {}/{} {} ({}): {} steps × {}, {} planned on the rig clock; ETA {}", p.run,
                   p.runs, r.config, what, r.steps.size(), r.repeats,
                   FormatDuration(r.PlannedDurationS()), FormatDuration(p.eta_wall_s)));
  next_plain_ = Clock::now() + std::chrono::milliseconds(static_cast<int>(o_.plain_every_s * 1000));
}

void TerminalConsole::OnMarker(const CampaignProgress& p, const samara::run_marker_t& marker) {
  if (o_.tty) return;
  if (marker.phase != samara::run_marker_t::PHASE_MEASURE) return;
  if (Clock::now() < next_plain_) return;
  next_plain_ = Clock::now() + std::chrono::milliseconds(static_cast<int>(o_.plain_every_s * 1000));
  Line(FormatProgress(p));
}

void TerminalConsole::OnTick(const CampaignProgress& p) {
  // Formatting costs more than the throttle's clock read: only when due.
  if (line_.terminal() && line_.Due()) line_.Show(FormatProgress(p));
}

void TerminalConsole::OnRunEnd(const RunRecord& r) {
  std::string faults;
  for (const std::string& f : r.faults) faults += "; " + f;
  Line(fmt::format(
      "run {}/{} {}: {}, {} messages, {} lost, {:.1f} s rig / {:.2f} s wall{} → {}{}", run_, runs_,
      r.config, r.status, r.messages, r.lost, r.rig_time_s, r.wall_time_s,
      r.steps_unsettled > 0 ? fmt::format(", {} windows began unsettled", r.steps_unsettled) : "",
      r.log, faults));
}

}  // namespace samara::runtime
