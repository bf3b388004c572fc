// lib/replay's pipeline on the shipped recorded campaigns: campaign folders
// list their (compressed) logs, a propeller campaign is reduced with the k_d
// of its own tare, every estimate carries its truth, and the replay files
// refuse to replace what exists.
#include "lib/replay/pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "lib/replay/recorded_run.h"
#include "lib/replay/replay_files.h"

namespace samara::replay {
namespace {

namespace fs = std::filesystem;

std::string Datasets(const std::string& rel) {
  return std::string(SAMARA_DATASETS_DIR) + "/" + rel;
}

TEST(FormatReplayProgress, SaysTheStageTheLogsTheBytesAndAnEtaWhileReading) {
  ReplayProgress p;
  p.stage = "reading logs";
  p.logs_done = 1;
  p.logs_total = 4;
  p.bytes_done = 100'000'000;
  p.bytes_total = 400'000'000;
  EXPECT_EQ(FormatReplayProgress(p, 2.5), "replay: reading logs, 1/4 logs, 100 of 400 MB, 2.5 s, ETA 0:08");
  p.stage = "fitting lift/drag";
  p.logs_done = 4;
  p.bytes_done = p.bytes_total;
  EXPECT_EQ(FormatReplayProgress(p, 9.0), "replay: fitting lift/drag, 4/4 logs, 400 of 400 MB, 9.0 s, ETA ?");
  p.stage = "reading logs";
  p.bytes_done = 0;
  EXPECT_EQ(FormatReplayProgress(p, 0.5).substr(0, 22), "replay: reading logs, ");
  EXPECT_NE(FormatReplayProgress(p, 0.5).find("ETA ?"), std::string::npos);
}

TEST(ListReplayInputs, CampaignFolderListsItsCompressedLogsInRunOrder) {
  auto in = ListReplayInputs({Datasets("campaigns/tare_prop")});
  ASSERT_TRUE(in.ok()) << in.status().ToString();
  ASSERT_EQ(in->size(), 4u);
  EXPECT_EQ(fs::path((*in)[0].path).filename(), "001_tare.lcm.xz");
  EXPECT_EQ(fs::path((*in)[3].path).filename(), "004_u275.lcm.xz");
  EXPECT_EQ((*in)[0].campaign_status, "complete");
  EXPECT_NE((*in)[0].listed_by.find("campaign.json"), std::string::npos);
  EXPECT_EQ(ListReplayInputs({Datasets("campaigns/nope")}).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ListReplayInputs({Datasets("rigs")}).status().code(), StatusCode::kInvalidArgument);
}

std::string SlurpFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path ScratchDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) /
                     ("pipeline_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A campaign folder may come from anyone: a campaign.json whose log names
// reach outside the folder is refused whole, naming the run.
TEST(ListReplayInputs, AHostileCampaignJsonIsRefused) {
  const std::string shipped = SlurpFile(Datasets("campaigns/tare_prop/campaign.json"));
  ASSERT_NE(shipped.find("\"002_static.lcm\""), std::string::npos);
  for (const std::string bad : {"../../../../etc/passwd", "/etc/passwd", "sub/002_static.lcm",
                                "..", ""}) {
    const fs::path dir = ScratchDir("hostile");
    std::string text = shipped;
    text.replace(text.find("\"002_static.lcm\""), 16, "\"" + bad + "\"");
    std::ofstream(dir / "campaign.json") << text;
    auto in = ListReplayInputs({dir.string()});
    ASSERT_FALSE(in.ok()) << bad;
    EXPECT_EQ(in.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(in.status().message().find("campaign.json: runs[1]: log \"" + bad +
                                         "\" is not a plain file name inside the campaign folder"),
              std::string::npos)
        << in.status().message();
    fs::remove_all(dir);
  }
}

uint32_t Crc32(const std::string& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// The shipped log with its block header claiming a 1 GiB dictionary (the
// header's CRC mended, so only the claim differs): the decoder would
// allocate that much, and is refused instead.
TEST(ReadRecordedLog, AnXzFileBeyondTheMemoryCapIsRefused) {
  std::string xz = SlurpFile(Datasets("campaigns/tare_prop/001_tare.lcm.xz"));
  ASSERT_GT(xz.size(), 32u);
  const size_t block = 12;  // after the stream header
  const size_t header_size = (static_cast<uint8_t>(xz[block]) + 1u) * 4u;
  const uint8_t flags = static_cast<uint8_t>(xz[block + 1]);
  ASSERT_EQ(flags & 0xC3, 0) << "one filter, no sizes in the header (as xz writes it)";
  ASSERT_EQ(static_cast<uint8_t>(xz[block + 2]), 0x21) << "LZMA2";
  ASSERT_EQ(static_cast<uint8_t>(xz[block + 3]), 0x01);
  xz[block + 4] = static_cast<char>(36);  // dictionary 2 << (36 / 2 + 11) = 1 GiB
  const uint32_t crc = Crc32(xz.substr(block, header_size - 4));
  for (int k = 0; k < 4; ++k) xz[block + header_size - 4 + k] = static_cast<char>(crc >> (8 * k));
  const fs::path dir = ScratchDir("xz_cap");
  const std::string path = (dir / "001_tare.lcm.xz").string();
  std::ofstream(path, std::ios::binary) << xz;
  auto log = ReadRecordedLog(path);
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(log.status().message().find("more than the 256 MiB cap"), std::string::npos)
      << log.status().message();
  EXPECT_NE(log.status().message().find(path), std::string::npos) << log.status().message();
  // The shipped file itself is within the cap, and a lower cap refuses it.
  EXPECT_TRUE(ReadXzFile(Datasets("campaigns/tare_prop/001_tare.lcm.xz")).ok());
  auto low = ReadXzFile(Datasets("campaigns/tare_prop/001_tare.lcm.xz"), uint64_t{16} << 20);
  ASSERT_FALSE(low.ok());
  EXPECT_NE(low.status().message().find("more than the 16 MiB cap"), std::string::npos)
      << low.status().message();
  fs::remove_all(dir);
}

TEST(Replay, PropellerRunsUseTheirCampaignsTareAndTruthIsBesideEachEstimate) {
  auto in = ListReplayInputs({Datasets("campaigns/tare_prop")});
  ASSERT_TRUE(in.ok());
  ReplayOptions options;
  int calls = 0;
  options.progress = [&calls](const ReplayProgress&) { ++calls; };
  options.jobs = 2;
  auto r = Replay(*in, options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(calls, 0);
  EXPECT_FALSE(r->input_problems);
  EXPECT_EQ(r->tare_points.size(), 4u);
  EXPECT_EQ(r->prop_points.size(), 12u);
  ASSERT_TRUE(r->tare && r->prop);
  EXPECT_NE(r->prop->k_d_source.find("tare of the same campaign"), std::string::npos);
  EXPECT_DOUBLE_EQ(r->prop->k_d, r->tare->k_d.value);
  EXPECT_FALSE(r->prop->motor_driven);  // no motor sweep in this replay
  EXPECT_DOUBLE_EQ(r->prop->spec.radius_m, 0.02);
  for (const Compared& c : r->Comparisons()) {
    ASSERT_TRUE(c.truth) << c.name;
    ASSERT_TRUE(c.error_in_se()) << c.name;
    EXPECT_LT(std::abs(*c.error_in_se()), 4.0) << c.name;
  }
  // Static points have v_s = 0; free-stream ones v_s = Ω r_m.
  for (const PropRow& p : r->prop_points) {
    if (p.config == "static") {
      EXPECT_EQ(p.point.v_s_m_per_s, 0.0);
    } else {
      EXPECT_NEAR(p.point.v_s_m_per_s, p.point.turntable_rad_per_s.mean * 0.247, 1e-9);
    }
  }
}

TEST(WriteReplayFiles, RefusesToReplaceAnythingWithoutForce) {
  auto in = ListReplayInputs({Datasets("campaigns/motor_sweep")});
  ASSERT_TRUE(in.ok());
  auto r = Replay(*in);
  ASSERT_TRUE(r.ok());
  char tmpl[] = "/tmp/samara_pipeline_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  ReplayFilesOptions o;
  o.figures = false;
  std::ofstream(dir + "/estimates.csv") << "mine";
  auto w = WriteReplayFiles(*r, dir, o);
  EXPECT_EQ(w.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(fs::exists(dir + "/points_motor.csv"));  // nothing written before the check
  o.existing = ExistingOutput::kReplace;
  w = WriteReplayFiles(*r, dir, o);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_TRUE(fs::exists(dir + "/points_motor.csv"));
  EXPECT_TRUE(fs::exists(dir + "/report.html"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace samara::replay
