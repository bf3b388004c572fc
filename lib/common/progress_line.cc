#include "lib/common/progress_line.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <limits>

namespace samara {

ProgressLine::ProgressLine(ProgressLineOptions options)
    : options_(options),
      terminal_(options.terminal.value_or(options.out != nullptr &&
                                          ::isatty(::fileno(options.out)) != 0)),
      start_(Clock::now()),
      next_refresh_(start_) {}

ProgressLine::~ProgressLine() { Erase(); }

double ProgressLine::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

bool ProgressLine::MayShow() const {
  return terminal_ && options_.out != nullptr && elapsed_s() >= options_.show_after_s;
}

bool ProgressLine::Due() const { return MayShow() && Clock::now() >= next_refresh_; }

void ProgressLine::Show(const std::string& text, bool force) {
  if (!MayShow()) return;
  const Clock::time_point now = Clock::now();
  if (!force && now < next_refresh_) return;
  next_refresh_ = now + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(options_.refresh_s));
  std::fprintf(options_.out, "\r\033[2K%s", text.c_str());
  std::fflush(options_.out);
  shown_ = true;
}

void ProgressLine::Erase() {
  if (!shown_) return;
  std::fputs("\r\033[2K", options_.out);
  std::fflush(options_.out);
  shown_ = false;
}

double EtaSeconds(double done, double total, double elapsed_s) {
  if (!(done > 0.0) || !(total >= done) || !(elapsed_s >= 0.0) || !std::isfinite(total) ||
      !std::isfinite(elapsed_s)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return elapsed_s * (total - done) / done;
}

std::string FormatDuration(double seconds) {
  // Past a year a count of hours means nothing (and llround would overflow).
  if (!(seconds >= 0.0) || !(seconds < 3.2e7)) return "--:--";
  const long long s = std::llround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02d}", s / 60, s % 60);
}

}  // namespace samara
