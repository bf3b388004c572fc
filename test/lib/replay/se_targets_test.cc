// `samara run --until-se`'s library half on the shipped recorded campaigns:
// IncrementalReplay, fed a campaign's logs one by one, ends where Replay()
// of the same logs ends (also when the propeller runs come before their
// tare, which then reduces them again); the lift/drag fit appears once
// three configurations exist; targets parse (list, TOML, JSON) and every
// bad one is refused; UntilSe says reached only once every SE is at or
// below its target.
#include "lib/replay/se_targets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace samara::replay {
namespace {

namespace fs = std::filesystem;

std::string Datasets(const std::string& rel) {
  return std::string(SAMARA_DATASETS_DIR) + "/" + rel;
}

std::vector<ReplayInput> Inputs(const std::string& campaign) {
  auto in = ListReplayInputs({Datasets(campaign)});
  EXPECT_TRUE(in.ok()) << in.status().ToString();
  return in.ok() ? *in : std::vector<ReplayInput>{};
}

void ExpectSameEstimates(const ReplayResult& a, const ReplayResult& b) {
  const std::vector<Compared> ca = a.Comparisons(), cb = b.Comparisons();
  ASSERT_EQ(ca.size(), cb.size());
  for (size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].name, cb[i].name);
    EXPECT_DOUBLE_EQ(ca[i].value, cb[i].value) << ca[i].name;
    EXPECT_DOUBLE_EQ(ca[i].se, cb[i].se) << ca[i].name;
  }
  EXPECT_EQ(a.PointCount(), b.PointCount());
  EXPECT_EQ(a.not_identified.size(), b.not_identified.size());
}

TEST(IncrementalReplay, WingCampaignLogByLogEndsAsTheWholeReplay) {
  const std::vector<ReplayInput> in = Inputs("campaigns/wing_w3");
  ASSERT_EQ(in.size(), 5u);
  IncrementalReplay inc;
  EXPECT_FALSE(inc.Identify().ok());  // nothing added yet
  for (size_t i = 0; i < in.size(); ++i) {
    const LogSummary& s = inc.Add(in[i]);
    EXPECT_TRUE(s.error.empty()) << s.error;
    EXPECT_GT(s.points, 0u);
    EXPECT_EQ(inc.logs(), i + 1);
    Result<ReplayResult> r = inc.Identify();
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->ctcq.size(), i + 1);
    // Eq. 21 needs three configurations: not identified yet is a note.
    EXPECT_EQ(r->wing.has_value(), i + 1 >= 3) << i;
    if (i + 1 < 3) {
      EXPECT_TRUE(std::any_of(r->notes.begin(), r->notes.end(), [](const std::string& n) {
        return n.find("needs at least 3") != std::string::npos;
      }));
    }
  }
  Result<ReplayResult> whole = Replay(in);
  ASSERT_TRUE(whole.ok());
  Result<ReplayResult> last = inc.Identify();
  ASSERT_TRUE(last.ok());
  ASSERT_TRUE(last->wing);
  ExpectSameEstimates(*last, *whole);
}

TEST(IncrementalReplay, PropellerLogsBeforeTheirTareAreReducedAgainWithItsKd) {
  std::vector<ReplayInput> in = Inputs("campaigns/tare_prop");
  ASSERT_EQ(in.size(), 4u);
  std::reverse(in.begin(), in.end());  // the tare comes last
  IncrementalReplay inc;
  // Without their tare (and no unpowered spins of their own) the propeller
  // logs cannot be reduced: nothing to identify yet.
  for (size_t i = 0; i + 1 < in.size(); ++i)
    EXPECT_NE(inc.Add(in[i]).error.find("needs the platform drag k_d"), std::string::npos);
  Result<ReplayResult> before = inc.Identify();
  ASSERT_FALSE(before.ok());
  EXPECT_NE(before.status().message().find("nothing to replay"), std::string::npos);
  EXPECT_TRUE(inc.Add(in.back()).error.empty());
  Result<ReplayResult> after = inc.Identify();
  Result<ReplayResult> whole = Replay(in);
  ASSERT_TRUE(after.ok() && whole.ok());
  ASSERT_TRUE(after->prop && after->tare);
  EXPECT_NE(after->prop->k_d_source.find("tare of the same campaign"), std::string::npos);
  EXPECT_DOUBLE_EQ(after->prop->k_d, whole->prop->k_d);
  EXPECT_DOUBLE_EQ(after->prop->k_d, after->tare->k_d.value);
  ExpectSameEstimates(*after, *whole);
}

TEST(ParseSeTargets, AListATomlFileAndAJsonFile) {
  auto t = ParseSeTargets("C_L0=5e-5,C_L1=8e-5,C_D0=2e-5,C_D1=9e-5");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  ASSERT_EQ(t->size(), 4u);
  EXPECT_EQ((*t)[2].name, "C_D0");
  EXPECT_DOUBLE_EQ((*t)[2].se, 2e-5);
  char tmpl[] = "/tmp/samara_se_targets_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  std::ofstream(dir + "/t.toml") << "# paper-level\nk_d = 1e-9\nkappa_p = 0.01\n";
  std::ofstream(dir + "/t.json") << R"({"k_m": 1e-5, "R_m": 2})";
  std::ofstream(dir + "/bad.toml") << "k_d = 1e-9\nc1 = \"small\"\n";
  std::ofstream(dir + "/zero.toml") << "k_d = 0.0\n";
  auto toml = ParseSeTargets(dir + "/t.toml");
  ASSERT_TRUE(toml.ok()) << toml.status().ToString();
  ASSERT_EQ(toml->size(), 2u);
  EXPECT_EQ((*toml)[1].name, "kappa_p");
  auto json = ParseSeTargets(dir + "/t.json");
  ASSERT_TRUE(json.ok()) << json.status().ToString();
  ASSERT_EQ(json->size(), 2u);
  for (const SeTarget& t : *json) EXPECT_DOUBLE_EQ(t.se, t.name == "R_m" ? 2.0 : 1e-5) << t.name;
  auto bad = ParseSeTargets(dir + "/bad.toml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.toml:2:"), std::string::npos)
      << bad.status().message();
  auto zero = ParseSeTargets(dir + "/zero.toml");
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("zero.toml:1:"), std::string::npos);
  EXPECT_NE(zero.status().message().find("finite and positive"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ParseSeTargets, EveryBadTargetIsRefusedWithItsName) {
  struct Case {
    const char* arg;
    const char* says;
  } cases[] = {
      {"C_X=1e-5", "unknown parameter 'C_X'"},
      {"C_L0=0", "finite and positive"},
      {"C_L0=-1e-5", "finite and positive"},
      {"C_L0=nan", "finite and positive"},
      {"C_L0=inf", "finite and positive"},
      {"C_L0=1e999", "out of range"},
      {"C_L0=5e-5x", "not a number"},
      {"C_L0=", "not a number"},
      {"C_L0=5e-5,C_L0=6e-5", "given twice"},
      {"C_L0=5e-5,", "not NAME=SE"},
      {"=5e-5", "not NAME=SE"},
      {"/no/such/targets.toml", "neither NAME=SE"},
      {"", "neither NAME=SE"},
  };
  for (const Case& c : cases) {
    auto t = ParseSeTargets(c.arg);
    ASSERT_FALSE(t.ok()) << c.arg;
    EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument) << c.arg;
    EXPECT_NE(t.status().message().find(c.says), std::string::npos)
        << c.arg << ": " << t.status().message();
  }
}

TEST(CheckSeTargetsReachable, ATargetNeedsARunThatIdentifiesIt) {
  auto t = ParseSeTargets("C_L0=5e-5,k_d=1e-9");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(CheckSeTargetsReachable(*t, {"wing", "tare"}).ok());
  Status s = CheckSeTargetsReachable(*t, {"wing"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("k_d"), std::string::npos) << s.message();
  EXPECT_TRUE(CheckSeTargetsReachable(*t, {"wing", "prop"}).ok());  // a prop run's own tare
  auto c3 = ParseSeTargets("c3=1e-9");
  ASSERT_TRUE(c3.ok());
  EXPECT_FALSE(CheckSeTargetsReachable(*c3, {"tare", "prop"}).ok());  // needs the motor constants
  EXPECT_TRUE(CheckSeTargetsReachable(*c3, {"tare", "prop", "motor"}).ok());
}

TEST(UntilSe, ReachedOnlyOnceEverySeIsAtOrBelowItsTarget) {
  const std::vector<ReplayInput> in = Inputs("campaigns/wing_w3");
  ASSERT_EQ(in.size(), 5u);
  Result<ReplayResult> whole = Replay(in);
  ASSERT_TRUE(whole.ok() && whole->wing);
  const double c_l0_se = whole->wing->fit.C_L0.se;
  ASSERT_TRUE(std::isfinite(c_l0_se) && c_l0_se > 0.0);

  // C_L0 at exactly the whole campaign's SE; C_D0 far looser.
  UntilSe u({{"C_L0", c_l0_se}, {"C_D0", 1.0}});
  std::vector<bool> reached;
  for (size_t i = 0; i < in.size(); ++i) {
    u.AddRun(in[i], static_cast<int>(i) + 1, 5);
    reached.push_back(u.all_reached());
    if (i < 2) {
      EXPECT_FALSE(u.progress()[0].se) << i;  // no lift/drag fit yet
      EXPECT_NE(u.ProgressLine().find("C_L0 not identified yet"), std::string::npos);
      EXPECT_TRUE(u.any_unidentified());
    }
  }
  EXPECT_TRUE(reached.back());
  EXPECT_FALSE(reached[0] || reached[1]);
  ASSERT_TRUE(u.progress()[0].se);
  EXPECT_DOUBLE_EQ(*u.progress()[0].se, c_l0_se);
  EXPECT_EQ(u.runs_checked(), 5);
  EXPECT_EQ(u.StopReason(), "until-se: every target standard error reached after run 5 of 5");
  EXPECT_NE(u.ProgressLine().find("every target reached"), std::string::npos) << u.ProgressLine();
  const nlohmann::json j = u.Json();
  EXPECT_EQ(j["all_reached"], true);
  EXPECT_EQ(j["checked_after_run"], 5);
  EXPECT_DOUBLE_EQ(j["targets"]["C_D0"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["se"]["C_L0"].get<double>(), c_l0_se);
  EXPECT_TRUE(j["not_reached"].empty());

  // A hair below the reached SE is not reached: the comparison is ≤ target.
  UntilSe tight({{"C_L0", c_l0_se * (1.0 - 1e-9)}});
  for (size_t i = 0; i < in.size(); ++i) tight.AddRun(in[i], static_cast<int>(i) + 1, 5);
  EXPECT_FALSE(tight.all_reached());
  EXPECT_FALSE(tight.any_unidentified());
  EXPECT_NE(tight.NotReached().find("C_L0 ("), std::string::npos) << tight.NotReached();
  EXPECT_EQ(tight.Json()["not_reached"][0], "C_L0");
  EXPECT_TRUE(tight.Json()["se"]["C_L0"].is_number());
}

}  // namespace
}  // namespace samara::replay
