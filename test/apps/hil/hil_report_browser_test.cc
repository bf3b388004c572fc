// The `samara hil` report page in headless Chromium (Debian's `chromium`,
// found at configure time): it opens from its folder, the browser draws it,
// and the figures it links show (the screenshot holds the figures'
// coloured traces, which the page's own text and tables do not have). The
// screenshot is kept in the build tree. Skips, saying why, where Chromium
// is absent.
#include <gtest/gtest.h>
#include <png.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "test/apps/hil/hil_cli_util.h"
#include "test/support/png_check.h"

namespace samara::testing {
namespace {

// Pixels of a colour, not a grey (figure traces, error bars, the phase
// bands; the page's text, tables and links are black, grey and blue lines).
double ColouredFraction(const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) return 0.0;
  image.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> px(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, px.data(), 0, nullptr)) return 0.0;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  size_t coloured = 0;
  for (size_t i = 0; i < n; ++i) {
    const int r = px[3 * i], g = px[3 * i + 1], b = px[3 * i + 2];
    const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
    if (hi - lo > 20) ++coloured;
  }
  return static_cast<double>(coloured) / n;
}

using HilReportPage = TempDirTest;

TEST_F(HilReportPage, OpensInHeadlessChromiumWithItsFigures) {
  const std::string chromium = SAMARA_CHROMIUM_PATH;
  if (chromium.empty()) {
    GTEST_SKIP() << "Chromium was not found at configure time (Debian package 'chromium'); "
                    "the report page is not screenshot";
  }
  const std::string out = Path("out");
  auto [code, text] =
      RunSamara({"hil", Write("plan.toml", ShortHilPlan(0.034)), "--rig",
                 Datasets("rigs/sim_hil.toml"), "--out", out, "--time-scale", "0", "--yes"},
                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  const std::string shot = SAMARA_SCREENSHOT_PATH;
  fs::remove(shot);
  constexpr int kWidth = 1000, kHeight = 3000;
  auto [rc, log] = RunProgram(
      {chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
       "--disable-background-networking", "--disable-component-update", "--disable-sync",
       "--disable-dev-shm-usage", "--hide-scrollbars", "--user-data-dir=" + Path("profile"),
       "--window-size=" + std::to_string(kWidth) + "," + std::to_string(kHeight),
       "--screenshot=" + shot, "file://" + fs::absolute(out + "/report.html").string()},
      Path("chromium.log"), std::chrono::seconds(120));
  ASSERT_EQ(rc, 0) << log;
  std::string why;
  ASSERT_TRUE(PngLooksDrawn(shot, kWidth, kHeight, 0.05, &why)) << why;
  // The figures (the trial and rate plots, the time series with their
  // shaded phases) are there: a page whose images did not load is black
  // text on white and grey table rules.
  const double coloured = ColouredFraction(shot);
  std::cout << "coloured: " << coloured * 100 << " % of the page\n";
  EXPECT_GT(coloured, 0.05) << "only " << coloured * 100 << " % of the page is coloured: " << shot;
  // And that check can fail: the same page without its figures.
  fs::create_directories(Path("bare"));
  fs::copy_file(out + "/report.html", Path("bare/report.html"));
  const std::string bare_shot = Path("bare.png");
  auto [rc2, log2] = RunProgram(
      {chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
       "--disable-background-networking", "--disable-component-update", "--disable-sync",
       "--disable-dev-shm-usage", "--hide-scrollbars", "--user-data-dir=" + Path("profile2"),
       "--window-size=" + std::to_string(kWidth) + "," + std::to_string(kHeight),
       "--screenshot=" + bare_shot, "file://" + fs::absolute(Path("bare/report.html")).string()},
      Path("chromium2.log"), std::chrono::seconds(120));
  ASSERT_EQ(rc2, 0) << log2;
  const double bare = ColouredFraction(bare_shot);
  std::cout << "without its figures: " << bare * 100 << " %\n";
  EXPECT_LT(bare, 0.02);
}

}  // namespace
}  // namespace samara::testing
