#include "drivers/ati/netft/protocol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "drivers/ati/common/units.h"

namespace samara::drivers::netft {
namespace {

TEST(RdtRequestTest, EncodesAllFourBytesOfSampleCount) {
  // The widely copied client writes the count with the wrong shifts and
  // would send 00 00 00 00 or garbage here.
  const auto bytes = EncodeRdtRequest({RdtCommand::kStartRealtime, 1000});
  const std::array<uint8_t, 8> expected = {0x12, 0x34, 0x00, 0x02, 0x00, 0x00, 0x03, 0xE8};
  EXPECT_EQ(bytes, expected);
  const auto big = EncodeRdtRequest({RdtCommand::kStartBuffered, 0x01020304});
  const std::array<uint8_t, 8> expected_big = {0x12, 0x34, 0x00, 0x03, 0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(big, expected_big);
  const auto bias = EncodeRdtRequest({RdtCommand::kSetSoftwareBias, 0});
  const std::array<uint8_t, 8> expected_bias = {0x12, 0x34, 0x00, 0x42, 0, 0, 0, 0};
  EXPECT_EQ(bias, expected_bias);
}

TEST(RdtRequestTest, DecodeRoundTripsAndRejectsBadHeaders) {
  const auto bytes = EncodeRdtRequest({RdtCommand::kStop, 77});
  auto r = DecodeRdtRequest(bytes);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->command, RdtCommand::kStop);
  EXPECT_EQ(r->sample_count, 77u);
  std::array<uint8_t, 8> bad = bytes;
  bad[0] = 0x34;
  EXPECT_EQ(DecodeRdtRequest(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(DecodeRdtRequest(std::span<const uint8_t>(bytes.data(), 7)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(RdtRecordTest, DecodesBigEndianSignedCounts) {
  // rdt 0x01020304, ft 5, status 0x80010000, Fx = -1, Fy = 1000000,
  // Fz = INT32_MIN, Tx = 0x7fffffff, Ty = -1000, Tz = 0.
  const std::vector<uint8_t> bytes = {0x01, 0x02, 0x03, 0x04, 0,    0,    0,    5,    0x80,
                                      0x01, 0x00, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x0F,
                                      0x42, 0x40, 0x80, 0x00, 0x00, 0x00, 0x7F, 0xFF, 0xFF,
                                      0xFF, 0xFF, 0xFF, 0xFC, 0x18, 0,    0,    0,    0};
  std::vector<RdtRecord> out;
  ASSERT_TRUE(DecodeRdtRecords(bytes, &out).ok());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].rdt_sequence, 0x01020304u);
  EXPECT_EQ(out[0].ft_sequence, 5u);
  EXPECT_EQ(out[0].status, 0x80010000u);
  EXPECT_EQ(out[0].counts, (std::array<int32_t, 6>{-1, 1000000, INT32_MIN, INT32_MAX, -1000, 0}));
  const auto encoded = EncodeRdtRecord(out[0]);
  EXPECT_TRUE(std::equal(encoded.begin(), encoded.end(), bytes.begin(), bytes.end()));
}

TEST(RdtRecordTest, BufferedDatagramsHoldSeveralRecordsAndOddLengthsAreRejected) {
  std::vector<uint8_t> datagram;
  for (uint32_t i = 0; i < 3; ++i) {
    RdtRecord r;
    r.rdt_sequence = 10 + i;
    r.counts[2] = static_cast<int32_t>(i) * -7;
    const auto b = EncodeRdtRecord(r);
    datagram.insert(datagram.end(), b.begin(), b.end());
  }
  std::vector<RdtRecord> out;
  ASSERT_TRUE(DecodeRdtRecords(datagram, &out).ok());
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].rdt_sequence, 12u);
  EXPECT_EQ(out[2].counts[2], -14);
  for (size_t len : {size_t{0}, size_t{1}, size_t{35}, size_t{37}, size_t{71}, size_t{108 - 1}}) {
    std::vector<uint8_t> bad(len, 0);
    std::vector<RdtRecord> none;
    Status s = DecodeRdtRecords(bad, &none);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << len;
    EXPECT_NE(s.message().find(std::to_string(len) + " bytes"), std::string::npos) << s.message();
    EXPECT_TRUE(none.empty());
  }
}

TEST(SequenceTrackerTest, CountsGapsAcrossTheWrap) {
  SequenceTracker t;
  EXPECT_EQ(t.Observe(0xFFFFFFFEu), SequenceTracker::Verdict::kInOrder);
  EXPECT_EQ(t.Observe(0xFFFFFFFFu), SequenceTracker::Verdict::kInOrder);
  EXPECT_EQ(t.Observe(0u), SequenceTracker::Verdict::kInOrder);  // wrap: a step of one
  EXPECT_EQ(t.dropped(), 0u);
  EXPECT_EQ(t.Observe(3u), SequenceTracker::Verdict::kInOrder);  // 1 and 2 lost
  EXPECT_EQ(t.dropped(), 2u);
  // A gap that straddles the wrap.
  SequenceTracker u;
  u.Observe(0xFFFFFFFDu);
  u.Observe(1u);  // FFFFFFFE, FFFFFFFF, 0 lost
  EXPECT_EQ(u.dropped(), 3u);
}

TEST(SequenceTrackerTest, ReorderedAndDuplicateRecordsAreNotDrops) {
  SequenceTracker t;
  t.Observe(1);
  t.Observe(3);
  EXPECT_EQ(t.dropped(), 1u);
  EXPECT_EQ(t.Observe(2), SequenceTracker::Verdict::kReordered);  // fills the gap
  EXPECT_EQ(t.dropped(), 0u);
  EXPECT_EQ(t.reordered(), 1u);
  EXPECT_EQ(t.Observe(2), SequenceTracker::Verdict::kDuplicate);
  EXPECT_EQ(t.Observe(3), SequenceTracker::Verdict::kDuplicate);
  EXPECT_EQ(t.duplicates(), 2u);
  EXPECT_EQ(t.dropped(), 0u);
  // Reordering across the wrap.
  SequenceTracker w;
  w.Observe(0xFFFFFFFEu);
  w.Observe(0u);
  EXPECT_EQ(w.dropped(), 1u);
  EXPECT_EQ(w.Observe(0xFFFFFFFFu), SequenceTracker::Verdict::kReordered);
  EXPECT_EQ(w.dropped(), 0u);
}

TEST(SequenceTrackerTest, LargeBackwardJumpIsARestart) {
  SequenceTracker t;
  t.Observe(5000);
  EXPECT_EQ(t.Observe(1), SequenceTracker::Verdict::kRestart);
  EXPECT_EQ(t.Observe(2), SequenceTracker::Verdict::kInOrder);
  EXPECT_EQ(t.dropped(), 0u);
  EXPECT_EQ(t.restarts(), 1u);
  // Long gaps: more than the 64-record window is still counted exactly.
  SequenceTracker g;
  g.Observe(10);
  g.Observe(1010);
  EXPECT_EQ(g.dropped(), 999u);
  EXPECT_EQ(g.Observe(1009), SequenceTracker::Verdict::kReordered);
  EXPECT_EQ(g.dropped(), 998u);
}

TEST(StatusWordTest, NamesFaultsAndSeparatesTheMonitorWarning) {
  EXPECT_EQ(ClassifyStatus(0), StatusSeverity::kHealthy);
  EXPECT_EQ(ClassifyStatus(0x80010000u), StatusSeverity::kWarning);
  EXPECT_EQ(ClassifyStatus(0x80020000u), StatusSeverity::kSerious);
  EXPECT_EQ(ClassifyStatus(0x00000004u), StatusSeverity::kSerious);
  EXPECT_EQ(DescribeStatus(0x80020000u), "0x80020000 (error summary, saturation or A/D error)");
  EXPECT_EQ(DescribeStatus(0x40000000u), "0x40000000 (CPU/RAM error)");
  const std::string all = DescribeStatus(0x20000000u | 0x10000000u | 0x00100000u | 0x00004000u |
                                         0x200u | 0x100u | 0x4u | 0x2u | 0x8u);
  for (const char* name :
       {"digital board", "analog board", "RDT communication", "watchdog", "excitation high",
        "excitation low", "temperature", "HTTP failure", "bit 0x00000008"}) {
    EXPECT_NE(all.find(name), std::string::npos) << name << " in " << all;
  }
}

TEST(CalInfoTest, RequestAndReplyRoundTrip) {
  const auto req = EncodeCalInfoRequest();
  EXPECT_EQ(req[0], 1);
  for (size_t i = 1; i < req.size(); ++i) EXPECT_EQ(req[i], 0);
  EXPECT_TRUE(CheckCalInfoRequest(req).ok());
  CalInfo info;
  info.force_units = 1;   // lbf
  info.torque_units = 4;  // N·mm
  info.counts_per_force = 123456;
  info.counts_per_torque = 789;
  info.scale_factors = {1, 2, 3, 4, 5, 65535};
  const auto bytes = EncodeCalInfoReply(info);
  EXPECT_EQ(bytes[0], 0x12);
  EXPECT_EQ(bytes[4], 0x00);
  EXPECT_EQ(bytes[5], 0x01);
  EXPECT_EQ(bytes[6], 0xE2);
  EXPECT_EQ(bytes[7], 0x40);
  auto back = DecodeCalInfoReply(bytes);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->counts_per_force, 123456u);
  EXPECT_EQ(back->counts_per_torque, 789u);
  EXPECT_EQ(back->scale_factors[5], 65535);
  auto s = ScalingFromCalInfo(*back);
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->ForceN(123456), ati::kNewtonsPerLbf, 1e-12);
  EXPECT_NEAR(s->TorqueNm(789 * 1000), 1.0, 1e-12);
  EXPECT_EQ(DecodeCalInfoReply(std::span<const uint8_t>(bytes.data(), 23)).status().code(),
            StatusCode::kDataLoss);
  info.torque_units = 9;
  EXPECT_EQ(DecodeCalInfoReply(EncodeCalInfoReply(info)).status().code(), StatusCode::kOutOfRange);
  info.torque_units = 3;
  info.counts_per_force = 0;
  EXPECT_EQ(DecodeCalInfoReply(EncodeCalInfoReply(info)).status().code(), StatusCode::kOutOfRange);
}

TEST(NetFtApiXmlTest, ParsesCalibrationFields) {
  const char* xml = R"(<?xml version="1.0"?><netft>
<runstat>0x00000000</runstat><cfgcalsn>FT27462</cfgcalsn>
<scfgfu>lbf</scfgfu><scfgtu>lbf-in</scfgtu>
<cfgcpf>2500</cfgcpf><cfgcpt>400</cfgcpt><comrdtrate>7000</comrdtrate>
<setbias>745;17;447;184;-596;-253</setbias>
</netft>)";
  auto s = ParseNetFtApiXml(xml, "box.xml");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->counts_per_force, 2500);
  EXPECT_EQ(s->counts_per_torque, 400);
  EXPECT_EQ(s->rdt_rate_hz, 7000);
  EXPECT_EQ(s->force_unit_name, "lbf");
  EXPECT_NEAR(s->ForceN(2500), ati::kNewtonsPerLbf, 1e-12);
  EXPECT_NEAR(s->TorqueNm(400), ati::kNewtonMetresPerLbfIn, 1e-12);
  auto nm = ParseNetFtApiXml(
      "<netft><scfgfu>N</scfgfu><scfgtu>Nmm</scfgtu><cfgcpf>1e6</cfgcpf><cfgcpt>1000</cfgcpt></"
      "netft>",
      "x");
  ASSERT_TRUE(nm.ok());
  EXPECT_NEAR(nm->TorqueNm(1000), 0.001, 1e-15);
  EXPECT_EQ(nm->rdt_rate_hz, 0);
}

TEST(NetFtApiXmlTest, ErrorsNameTheElement) {
  auto missing = ParseNetFtApiXml("<netft><cfgcpf>1</cfgcpf></netft>", "box.xml");
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.status().message().find("cfgcpt"), std::string::npos);
  auto bad = ParseNetFtApiXml(
      "<netft>\n<scfgfu>N</scfgfu><scfgtu>Nm</scfgtu>\n<cfgcpf>12x</cfgcpf><cfgcpt>1</cfgcpt></"
      "netft>",
      "box.xml");
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("box.xml:3:1: <cfgcpf>"), std::string::npos)
      << bad.status().message();
  auto units = ParseNetFtApiXml(
      "<netft><scfgfu>furlongs</scfgfu><scfgtu>Nm</scfgtu><cfgcpf>1</cfgcpf><cfgcpt>1</cfgcpt></"
      "netft>",
      "box.xml");
  EXPECT_NE(units.status().message().find("furlongs"), std::string::npos);
  auto zero = ParseNetFtApiXml(
      "<netft><scfgfu>N</scfgfu><scfgtu>Nm</scfgtu><cfgcpf>0</cfgcpf><cfgcpt>1</cfgcpt></netft>",
      "b");
  EXPECT_EQ(zero.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(ParseNetFtApiXml("<netft><cfgcpf>1</netft>", "b").status().code(),
            StatusCode::kInvalidArgument);
}

TEST(NetFtApiXmlTest, ActiveConfigurationAndItsPage) {
  EXPECT_EQ(NetFtApiPath(3), "/netftapi2.xml?index=3");
  auto active =
      ParseActiveConfiguration("<netft><setcfgsel> 2 </setcfgsel><cfgcpf>1</cfgcpf></netft>", "p");
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  EXPECT_EQ(*active, 2);
  auto none = ParseActiveConfiguration("<netft><cfgcpf>1</cfgcpf></netft>", "p");
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(none.status().message().find("setcfgsel"), std::string::npos);
  for (const char* bad :
       {"<netft><setcfgsel>x</setcfgsel></netft>", "<netft><setcfgsel>-1</setcfgsel></netft>",
        "<netft><setcfgsel>16</setcfgsel></netft>"}) {
    EXPECT_EQ(ParseActiveConfiguration(bad, "p").status().code(), StatusCode::kInvalidArgument)
        << bad;
  }
  auto named = ParseNetFtApiXml(
      "<netft><cfgnam>bench</cfgnam><scfgfu>N</scfgfu><scfgtu>Nm</scfgtu><cfgcpf>1</cfgcpf>"
      "<cfgcpt>1</cfgcpt></netft>",
      "p");
  ASSERT_TRUE(named.ok());
  EXPECT_EQ(named->configuration_name, "bench");
}

}  // namespace
}  // namespace samara::drivers::netft
