// The page itself, in headless Chromium (Debian's `chromium`, found at
// configure time), after some seconds of a simulated wing run: it receives
// the stream, draws every plot (coloured data pixels on each canvas), shows
// no console error, and its screenshot is not blank. Skipped, with the
// reason, where Chromium is absent.
#include <openssl/evp.h>
#include <png.h>

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "test/apps/dashboard/dashboard_cli_util.h"
#include "test/apps/dashboard/headless_chromium.h"

namespace samara::dashboard::testing {
namespace {

std::vector<uint8_t> Base64Decode(const std::string& text) {
  std::vector<uint8_t> out(3 * text.size() / 4 + 3);
  const int n = EVP_DecodeBlock(out.data(), reinterpret_cast<const unsigned char*>(text.data()),
                                static_cast<int>(text.size()));
  if (n < 0) return {};
  size_t size = static_cast<size_t>(n);
  // EVP_DecodeBlock counts the padding as data.
  for (size_t k = text.size(); k > 0 && text[k - 1] == '='; --k) --size;
  out.resize(size);
  return out;
}

struct Image {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;
};

Image DecodePng(const std::vector<uint8_t>& png) {
  Image img;
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&p, png.data(), png.size())) return img;
  p.format = PNG_FORMAT_RGBA;
  img.rgba.resize(PNG_IMAGE_SIZE(p));
  if (!png_image_finish_read(&p, nullptr, img.rgba.data(), 0, nullptr)) return {};
  img.width = p.width;
  img.height = p.height;
  return img;
}

TEST(DashboardPage, DrawsEveryPlotInHeadlessChromiumWithNoConsoleError) {
  const std::string chromium = SAMARA_CHROMIUM_PATH;
  if (chromium.empty()) {
    GTEST_SKIP() << "Chromium was not found at configure time (Debian package 'chromium'); "
                    "the page test needs it";
  }
  const std::string url = "udpm://239.255.76.67:7725?ttl=0";
  const fs::path dir = samara::logio::testing::MakeTempDir("dashboard-page");
  Listener listener(url);
  DashboardProcess dash(dir, "page", {"--url", url, "--listen", "127.0.0.1:0"});
  ASSERT_GT(dash.port(), 0) << dash.err();
  Child drive(
      {SAMARA_CLI_PATH, "drive", SimWingPath(), "--url", url, "--time-scale", "10", "--quiet"},
      (dir / "drive.out").string(), (dir / "drive.err").string());
  // A few seconds of the run: the turntable moves and a window has completed.
  ASSERT_TRUE(WaitFor(
      [&] {
        const json s = dash.State();
        return s.is_object() && s["estimates"].is_object() && s["estimates"]["n_points"] >= 1 &&
               s["turntable_rate_rad_per_s"].is_number() && s["turntable_rate_rad_per_s"] > 1.0;
      },
      60))
      << dash.State().dump().substr(0, 2000);

  HeadlessChromium browser(chromium, (dir / "profile").string(), (dir / "chromium.log").string());
  ASSERT_TRUE(browser.started());
  json target = browser.Call("Target.createTarget", {{"url", "about:blank"}});
  ASSERT_TRUE(target.contains("targetId")) << target.dump() << ReadText(dir / "chromium.log");
  json attached =
      browser.Call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}});
  ASSERT_TRUE(attached.contains("sessionId")) << attached.dump();
  const std::string session = attached["sessionId"];
  browser.Call("Runtime.enable", json::object(), session);
  browser.Call("Log.enable", json::object(), session);
  browser.Call("Page.enable", json::object(), session);
  browser.Call("Emulation.setDeviceMetricsOverride",
               {{"width", 1400}, {"height", 1500}, {"deviceScaleFactor", 1}, {"mobile", false}},
               session);
  const std::string page = "http://127.0.0.1:" + std::to_string(dash.port()) + "/";
  json nav = browser.Call("Page.navigate", {{"url", page}}, session);
  ASSERT_TRUE(nav.contains("frameId")) << nav.dump();

  // Let the page follow the run until the fit has two points to draw.
  auto dataset = [&] {
    json r =
        browser.Call("Runtime.evaluate",
                     {{"expression", "JSON.stringify(Object.assign({}, document.body.dataset))"},
                      {"returnByValue", true}},
                     session);
    return r.contains("result") && r["result"].contains("value")
               ? json::parse(r["result"]["value"].get<std::string>(), nullptr, false)
               : json();
  };
  json d;
  ASSERT_TRUE(WaitFor(
      [&] {
        browser.Pump(0.5);
        d = dataset();
        const json s = dash.State();
        return d.is_object() && std::stoi(d["events"].get<std::string>()) >= 20 &&
               std::stoi(d["drawn"].get<std::string>()) >= 7 && s["estimates"]["n_points"] >= 2;
      },
      90))
      << d.dump();
  browser.Pump(1.0);  // one more redraw with the fitted curve
  d = dataset();
  EXPECT_EQ(d["errors"], "0") << d.dump();
  // Coloured data pixels on every chart (axes, grid and text are grey).
  std::map<std::string, int> ink;
  std::stringstream ss(d["ink"].get<std::string>());
  for (std::string item; std::getline(ss, item, ',');) {
    const size_t colon = item.find(':');
    ink[item.substr(0, colon)] = std::stoi(item.substr(colon + 1));
  }
  for (const char* chart :
       {"rate", "force", "torque", "thrust", "power", "points_thrust", "points_torque"}) {
    EXPECT_GT(ink[chart], 20) << chart << " in " << d["ink"];
  }
  json text = browser.Call("Runtime.evaluate",
                           {{"expression",
                             "document.getElementById('e-ct').textContent + '|' + "
                             "document.getElementById('link').textContent"},
                            {"returnByValue", true}},
                           session);
  EXPECT_NE(text["result"]["value"].get<std::string>().find("±"), std::string::npos) << text.dump();
  EXPECT_NE(text["result"]["value"].get<std::string>().find("|live"), std::string::npos)
      << text.dump();

  json shot = browser.Call("Page.captureScreenshot", {{"format", "png"}}, session);
  ASSERT_TRUE(shot.contains("data")) << shot.dump().substr(0, 300);
  const std::vector<uint8_t> png = Base64Decode(shot["data"].get<std::string>());
  {
    std::ofstream out(std::string(SAMARA_SCREENSHOT_PATH), std::ios::binary);
    out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  }
  const Image img = DecodePng(png);
  ASSERT_EQ(img.width, 1400u);
  ASSERT_GT(img.height, 0u);
  // Not blank: many pixels differ from the background, and some carry the
  // plots' colours.
  const size_t n = static_cast<size_t>(img.width) * img.height;
  std::map<uint32_t, size_t> colours;
  size_t saturated = 0;
  for (size_t k = 0; k < n; ++k) {
    const uint8_t* p = &img.rgba[4 * k];
    ++colours[(uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2]];
    if (std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}) > 80) ++saturated;
  }
  size_t background = 0;
  for (const auto& [c, count] : colours) background = std::max(background, count);
  EXPECT_GT(n - background, n / 10) << "the screenshot is mostly one colour";
  EXPECT_GT(colours.size(), 200u);
  EXPECT_GT(saturated, n / 1000) << "no plot colours in the screenshot";

  // No console error, no uncaught exception, no failed load on the page.
  for (const json& ev : browser.events()) {
    if (ev.value("sessionId", "") != session) continue;
    const std::string method = ev.value("method", "");
    if (method == "Runtime.exceptionThrown") ADD_FAILURE() << ev.dump();
    if (method == "Runtime.consoleAPICalled" &&
        (ev["params"]["type"] == "error" || ev["params"]["type"] == "assert")) {
      ADD_FAILURE() << ev.dump();
    }
    if (method == "Log.entryAdded" && ev["params"]["entry"]["level"] == "error")
      ADD_FAILURE() << ev.dump();
  }
  browser.Call("Browser.close");
  drive.Signal(SIGINT);
  drive.Wait();
  EXPECT_EQ(dash.Stop(), 0);
  RemoveBrowserDir(dir);
}

}  // namespace
}  // namespace samara::dashboard::testing
