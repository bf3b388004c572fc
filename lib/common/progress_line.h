// The one status line of a long command on a terminal: rewritten in place
// ("\r", erase line), at most every refresh_s, shown only once the work has
// taken show_after_s (a quick command prints nothing), and erased before
// anything else is printed or when the work ends. Off a terminal it prints
// nothing: a log file or a pipe gets the command's own lines only.
#pragma once

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

namespace samara {

struct ProgressLineOptions {
  std::FILE* out = stderr;
  std::optional<bool> terminal;  // default: whether `out` is a terminal
  double show_after_s = 0.0;
  double refresh_s = 0.1;
};

class ProgressLine {
 public:
  explicit ProgressLine(ProgressLineOptions options = {});
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Shows `text` in place of the line, unless it is too early or too soon
  // after the last refresh (`force`: whenever the line may show at all).
  void Show(const std::string& text, bool force = false);
  // Whether Show would draw now (so a caller builds the text only then).
  bool Due() const;
  // Erases the line (before printing a line of one's own; at the end).
  void Erase();

  bool terminal() const { return terminal_; }
  bool shown() const { return shown_; }
  double elapsed_s() const;

 private:
  using Clock = std::chrono::steady_clock;
  bool MayShow() const;  // a terminal, and the work has taken show_after_s
  ProgressLineOptions options_;
  bool terminal_;
  Clock::time_point start_;
  Clock::time_point next_refresh_;
  bool shown_ = false;
};

// Seconds left if the rest goes at the rate so far; NaN while nothing is
// done or when the numbers mean nothing.
double EtaSeconds(double done, double total, double elapsed_s);

// "m:ss" or "h:mm:ss"; "--:--" for a time not known (NaN, negative).
std::string FormatDuration(double seconds);

}  // namespace samara
