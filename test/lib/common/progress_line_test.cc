#include "lib/common/progress_line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

namespace samara {
namespace {

// What the line wrote into a temporary file standing in for the terminal.
class Screen {
 public:
  Screen() : f_(std::tmpfile()) {}
  ~Screen() { std::fclose(f_); }
  std::FILE* file() { return f_; }
  std::string Text() {
    std::fflush(f_);
    std::string s;
    std::rewind(f_);
    char buf[256];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f_)) > 0) s.append(buf, n);
    return s;
  }

 private:
  std::FILE* f_;
};

ProgressLineOptions On(std::FILE* out, std::optional<bool> terminal, double show_after_s = 0.0,
                       double refresh_s = 0.0) {
  ProgressLineOptions o;
  o.out = out;
  o.terminal = terminal;
  o.show_after_s = show_after_s;
  o.refresh_s = refresh_s;
  return o;
}

TEST(ProgressLineTest, RewritesOneLineInPlaceAndErasesItAtTheEnd) {
  Screen screen;
  {
    ProgressLine line(On(screen.file(), true));
    line.Show("step 1/3");
    line.Show("step 2/3");
    EXPECT_TRUE(line.shown());
  }
  EXPECT_EQ(screen.Text(), "\r\033[2Kstep 1/3\r\033[2Kstep 2/3\r\033[2K");
}

TEST(ProgressLineTest, OffATerminalPrintsNothing) {
  Screen screen;
  {
    ProgressLine line(On(screen.file(), std::nullopt));  // a file is no terminal
    EXPECT_FALSE(line.terminal());
    line.Show("step 1/3", /*force=*/true);
    EXPECT_FALSE(line.Due());
  }
  EXPECT_EQ(screen.Text(), "");
}

TEST(ProgressLineTest, AQuickCommandShowsNothingAndRefreshesAreThrottled) {
  Screen screen;
  ProgressLine quick(On(screen.file(), true, /*show_after_s=*/60.0));
  quick.Show("never", /*force=*/true);
  EXPECT_FALSE(quick.Due());
  EXPECT_EQ(screen.Text(), "");

  ProgressLine line(On(screen.file(), true, 0.0, /*refresh_s=*/60.0));
  EXPECT_TRUE(line.Due());
  line.Show("first");
  EXPECT_FALSE(line.Due());
  line.Show("too soon");
  line.Show("forced", /*force=*/true);
  line.Erase();
  EXPECT_FALSE(line.shown());
  EXPECT_EQ(screen.Text(), "\r\033[2Kfirst\r\033[2Kforced\r\033[2K");
}

TEST(ProgressLineTest, ShowsOnceTheWorkHasTakenItsDelay) {
  Screen screen;
  ProgressLine line(On(screen.file(), true, /*show_after_s=*/0.05));
  line.Show("early");
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_GE(line.elapsed_s(), 0.05);
  line.Show("late");
  EXPECT_EQ(screen.Text(), "\r\033[2Klate");
  line.Erase();
}

TEST(ProgressLineTest, EtaIsTheRestAtTheRateSoFar) {
  EXPECT_DOUBLE_EQ(EtaSeconds(1, 4, 10.0), 30.0);
  EXPECT_DOUBLE_EQ(EtaSeconds(4, 4, 10.0), 0.0);
  EXPECT_TRUE(std::isnan(EtaSeconds(0, 4, 10.0)));    // nothing done yet
  EXPECT_TRUE(std::isnan(EtaSeconds(5, 4, 10.0)));    // more done than there is
  EXPECT_TRUE(std::isnan(EtaSeconds(1, NAN, 10.0)));  // total unknown
  EXPECT_TRUE(std::isnan(EtaSeconds(1, 4, -1.0)));
}

TEST(ProgressLineTest, DurationsAsAClockReads) {
  EXPECT_EQ(FormatDuration(0.0), "0:00");
  EXPECT_EQ(FormatDuration(59.6), "1:00");
  EXPECT_EQ(FormatDuration(125.0), "2:05");
  EXPECT_EQ(FormatDuration(3723.0), "1:02:03");
  EXPECT_EQ(FormatDuration(-1.0), "--:--");
  EXPECT_EQ(FormatDuration(NAN), "--:--");
  EXPECT_EQ(FormatDuration(1e308), "--:--");  // no overflow into a negative count
}

}  // namespace
}  // namespace samara
