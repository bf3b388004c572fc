// `samara doctor` on an emulated rig: a Net F/T, an ODrive and a GPD-3303S
// emulator, good and broken (a node without permission, an unreachable
// Net F/T, a namespace without the multicast route).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "drivers/io/net/tcp.h"
#include "drivers/io/net/udp_socket.h"
#include "test/emulators/gpd3303/gpd3303_emulator.h"
#include "test/emulators/netft/netft_emulator.h"
#include "test/emulators/odrive/odrive_emulator.h"

namespace samara {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class DoctorCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("samara_doctor_cli_{}", ::getpid());
    fs::create_directories(dir_);
    emulators::NetFtEmulatorOptions n;
    drivers::netft::CalInfo zero, active;
    zero.counts_per_force = 1000000;
    active.force_units = 1;
    active.torque_units = 1;
    active.counts_per_force = 2500;
    active.counts_per_torque = 400;
    n.configurations = {zero, active};
    n.active_configuration = 1;
    auto netft = emulators::NetFtEmulator::Start(n);
    ASSERT_TRUE(netft.ok()) << netft.status().ToString();
    netft_ = std::move(netft).value();
    auto odrive = emulators::OdriveEmulator::Start({});
    ASSERT_TRUE(odrive.ok()) << odrive.status().ToString();
    odrive_ = std::move(odrive).value();
    emulators::Gpd3303EmulatorOptions g;
    g.time_scale = 0.05;
    auto gpd = emulators::Gpd3303Emulator::Start(g);
    ASSERT_TRUE(gpd.ok()) << gpd.status().ToString();
    gpd_ = std::move(gpd).value();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Rig(uint16_t http_port) const {
    return Rig(netft_->rdt_port(), http_port, netft_->tcp_port(), "xml");
  }
  std::string Rig(uint16_t rdt_port, uint16_t http_port, uint16_t tcp_port,
                  const std::string& calinfo_source) const {
    return fmt::format(R"([rig]
name = "emulated"

[limits]
max_turntable_rate_rad_per_s = 10.0
max_turntable_accel_rad_per_s2 = 5.0
max_supply_voltage_V = 3.0
max_supply_current_A = 3.0
command_timeout_s = 0.5

[devices.load_cell]
kind = "force_torque"
uri = "netft://127.0.0.1:{}"
http_port = {}
tcp_port = {}
calinfo_source = "{}"

[devices.turntable]
kind = "turntable"
uri = "odrive://{}"
reply_timeout_s = 0.2

[devices.supply]
kind = "supply"
uri = "gpd3303://{}"
response_time_scale = 0.05
)",
                       rdt_port, http_port, tcp_port, calinfo_source, odrive_->path(),
                       gpd_->path());
  }

  // Runs `prefix samara doctor ARGS` with the output in files.
  CliRun Doctor(const std::string& args, const std::string& prefix = "") {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = fmt::format("{} '{}' doctor {} >'{}' 2>'{}'", prefix, SAMARA_CLI_PATH,
                                        args, out.string(), err.string());
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(out);
    r.err = Slurp(err);
    return r;
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  static const nlohmann::json* Find(const nlohmann::json& j, const std::string& device,
                                    const std::string& check) {
    for (const auto& c : j["checks"]) {
      if (c["device"] == device && c["check"] == check) return &c;
    }
    return nullptr;
  }

  fs::path dir_;
  std::unique_ptr<emulators::NetFtEmulator> netft_;
  std::unique_ptr<emulators::OdriveEmulator> odrive_;
  std::unique_ptr<emulators::Gpd3303Emulator> gpd_;
};

TEST_F(DoctorCliTest, AnEmulatedRigPassesAndNothingMoves) {
  const std::string rig = Write("rig.toml", Rig(netft_->http_port()));
  const std::string json = (dir_ / "doctor.json").string();
  CliRun r =
      Doctor(fmt::format("'{}' --json '{}' --url 'udpm://239.255.76.67:7667?ttl=0'", rig, json));
  std::printf("%s", r.out.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  auto j = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(j["summary"]["fail"], 0);
  for (const auto& c : j["checks"]) {
    EXPECT_NE(c["status"], "FAIL") << c.dump();
    EXPECT_TRUE(c.contains("device") && c.contains("check") && c.contains("message"));
  }
  // Which configuration is active, read as ATI's demo does.
  const nlohmann::json* config = Find(j, "load_cell", "configuration");
  ASSERT_NE(config, nullptr);
  EXPECT_NE(config->at("message").get<std::string>().find("active configuration 1"),
            std::string::npos);
  EXPECT_NE(config->at("message").get<std::string>().find("2500 counts/lbf"), std::string::npos);
  const nlohmann::json* odrive = Find(j, "turntable", "identify");
  ASSERT_NE(odrive, nullptr);
  EXPECT_NE(odrive->at("message").get<std::string>().find("firmware 0.5.6"), std::string::npos);
  const nlohmann::json* gpd = Find(j, "supply", "identify");
  ASSERT_NE(gpd, nullptr);
  EXPECT_NE(gpd->at("message").get<std::string>().find("GPD-3303S"), std::string::npos);
  // In the tests' namespace the group's route is on lo (a PASS); on a
  // host's own network it is wherever that host routes it.
  const char* in_netns = std::getenv("SAMARA_IN_NETNS");
  const bool private_netns = in_netns != nullptr && std::string(in_netns) == "1";
  for (const char* lcm : {"route", "ttl", "self-test"}) {
    const nlohmann::json* c = Find(j, "lcm", lcm);
    ASSERT_NE(c, nullptr) << lcm;
    if (private_netns || std::string(lcm) != "route") {
      EXPECT_EQ(c->at("status"), "PASS") << c->dump();
    } else {
      EXPECT_NE(c->at("status"), "FAIL") << c->dump();
    }
  }
  ASSERT_NE(Find(j, "clock", "sync"), nullptr);
  // One line per check, then the summary.
  EXPECT_EQ(static_cast<size_t>(std::count(r.out.begin(), r.out.end(), '\n')),
            j["checks"].size() + 1);
  // The RDT stream answered on the URI's port.
  const nlohmann::json* rdt = Find(j, "load_cell", "rdt");
  ASSERT_NE(rdt, nullptr);
  EXPECT_EQ(rdt->at("status"), "PASS") << rdt->dump();
  EXPECT_NE(rdt->at("message").get<std::string>().find(
                fmt::format("UDP port 127.0.0.1:{}", netft_->rdt_port())),
            std::string::npos)
      << rdt->dump();
  // Nothing moved: the ODrive was only read, the supply only asked, the Net
  // F/T asked for one record and no more.
  EXPECT_EQ(odrive_->commands('w'), 0u);
  EXPECT_EQ(odrive_->commands('v'), 0u);
  EXPECT_EQ(odrive_->axis_state(0), 1);  // idle
  EXPECT_FALSE(gpd_->output_on());
  EXPECT_EQ(netft_->command_count(drivers::netft::RdtCommand::kStartRealtime), 1);
  EXPECT_EQ(netft_->last_sample_count(), 1u);
}

TEST_F(DoctorCliTest, BrokenItemsFailWithTheirFix) {
  // A Net F/T whose web page does not answer, with the rig file taking its
  // counts from that page.
  uint16_t dead;
  {
    auto l = io::TcpListener::Listen("127.0.0.1", 0);
    ASSERT_TRUE(l.ok());
    dead = l->local_port();
  }
  const std::string rig = Write("rig.toml", Rig(dead));
  // The supply's node readable by its owner only, checked for another
  // account (as an administrator checks the operator's).
  ASSERT_EQ(::chmod(gpd_->path().c_str(), 0600), 0);
  ASSERT_EQ(::chmod(odrive_->path().c_str(), 0666), 0);
  const std::string json = (dir_ / "broken.json").string();
  CliRun r =
      Doctor(fmt::format("'{}' --json '{}' --as-user 65534 --timeout-ms 300 "
                         "--url 'udpm://239.255.76.67:7667?ttl=0'",
                         rig, json));
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;  // kExitDeviceFault
  EXPECT_NE(r.err.find("2 checks failed"), std::string::npos) << r.err;
  auto j = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(j["summary"]["fail"], 2);
  const nlohmann::json* address = Find(j, "load_cell", "address");
  ASSERT_NE(address, nullptr);
  EXPECT_EQ(address->at("status"), "WARN");
  EXPECT_NE(address->at("message").get<std::string>().find("ping 127.0.0.1"), std::string::npos);
  EXPECT_EQ(Find(j, "load_cell", "rdt")->at("status"), "PASS");
  const nlohmann::json* config = Find(j, "load_cell", "configuration");
  ASSERT_NE(config, nullptr);
  EXPECT_EQ(config->at("status"), "FAIL");
  EXPECT_NE(config->at("message").get<std::string>().find("use calinfo_source = \"tcp\""),
            std::string::npos)
      << config->dump();
  const nlohmann::json* node = Find(j, "supply", "node");
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->at("status"), "FAIL");
  EXPECT_NE(node->at("message").get<std::string>().find("not readable and writable by"),
            std::string::npos);
  EXPECT_NE(node->at("message").get<std::string>().find("99-samara.rules"), std::string::npos);
  EXPECT_EQ(Find(j, "supply", "identify"), nullptr);  // never opened
  EXPECT_EQ(Find(j, "turntable", "node")->at("status"), "PASS");
  EXPECT_NE(r.out.find("FAIL  supply: node:"), std::string::npos) << r.out;
}

TEST_F(DoctorCliTest, ANamespaceWithoutTheMulticastRouteFailsTheLcmChecks) {
  if (std::string(UNSHARE_PATH).empty() || std::string(IP_PATH).empty() ||
      std::system(fmt::format("'{}' -n true 2>/dev/null", UNSHARE_PATH).c_str()) != 0) {
    GTEST_SKIP() << "no network namespaces here (unshare -n)";
  }
  const std::string rig = std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml";
  const std::string json = (dir_ / "route.json").string();
  // Loopback up, and no 224.0.0.0/4 route: what a fresh lab PC often has.
  CliRun r =
      Doctor(fmt::format("'{}' --json '{}' --url 'udpm://239.255.76.67:7667?ttl=0'", rig, json),
             fmt::format("'{}' -n sh -c \"'{}' link set lo up && exec \\\"\\$0\\\" \\\"\\$@\\\"\"",
                         UNSHARE_PATH, IP_PATH));
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  auto j = nlohmann::json::parse(Slurp(json));
  const nlohmann::json* route = Find(j, "lcm", "route");
  ASSERT_NE(route, nullptr) << r.out;
  EXPECT_EQ(route->at("status"), "FAIL");
  EXPECT_NE(route->at("message").get<std::string>().find("ip route add 224.0.0.0/4 dev lo"),
            std::string::npos);
}

// A box with its web server off streams all the same: the RDT check passes
// and the web page is a WARN. An RDT port that is wrong FAILs, naming it.
TEST_F(DoctorCliTest, TheNetFtIsProbedOnItsRdtPortNotOnlyItsWebPage) {
  emulators::NetFtEmulatorOptions n;
  n.http_off = true;
  auto box = emulators::NetFtEmulator::Start(n);
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  const std::string rig =
      Write("rig.toml", Rig((*box)->rdt_port(), (*box)->http_port(), (*box)->tcp_port(), "tcp"));
  const std::string json = (dir_ / "http_off.json").string();
  const auto t0 = std::chrono::steady_clock::now();
  CliRun r = Doctor(fmt::format("'{}' --json '{}' --timeout-ms 1000 --url memq://", rig, json));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s(doctor took %.2f s)\n", r.out.c_str(), took);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  auto j = nlohmann::json::parse(Slurp(json));
  const nlohmann::json* rdt = Find(j, "load_cell", "rdt");
  ASSERT_NE(rdt, nullptr) << j.dump();
  EXPECT_EQ(rdt->at("status"), "PASS") << rdt->dump();
  const nlohmann::json* address = Find(j, "load_cell", "address");
  ASSERT_NE(address, nullptr);
  EXPECT_EQ(address->at("status"), "WARN") << address->dump();
  EXPECT_NE(address->at("message").get<std::string>().find(
                fmt::format("HTTP port {}", (*box)->http_port())),
            std::string::npos);
  EXPECT_EQ((*box)->command_count(drivers::netft::RdtCommand::kStartRealtime), 1);

  // The same box, the URI naming a UDP port where nothing streams.
  uint16_t wrong = 0;
  {
    auto s = io::UdpSocket::Bind("127.0.0.1", 0);
    ASSERT_TRUE(s.ok());
    wrong = s->local_port();
  }
  Write("rig.toml", Rig(wrong, (*box)->http_port(), (*box)->tcp_port(), "tcp"));
  const std::string json2 = (dir_ / "wrong_port.json").string();
  r = Doctor(fmt::format("'{}' --json '{}' --timeout-ms 1000 --url memq://", rig, json2));
  std::printf("%s", r.out.c_str());
  EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
  j = nlohmann::json::parse(Slurp(json2));
  rdt = Find(j, "load_cell", "rdt");
  ASSERT_NE(rdt, nullptr) << j.dump();
  EXPECT_EQ(rdt->at("status"), "FAIL");
  EXPECT_NE(rdt->at("message").get<std::string>().find(fmt::format("127.0.0.1:{}", wrong)),
            std::string::npos)
      << rdt->dump();
  EXPECT_EQ((*box)->command_count(drivers::netft::RdtCommand::kStartRealtime), 1);
}

// Inside the tests' namespace the group's route is on lo: PASS (the first
// test). Here a namespace of the test's own where 224.0.0.0/4 goes over a
// veth, as a lab PC's default route does: WARN naming it, with the fix.
TEST_F(DoctorCliTest, AMulticastRouteOffLoopbackIsAWarningNamingTheInterface) {
  if (std::string(UNSHARE_PATH).empty() || std::string(IP_PATH).empty()) {
    GTEST_SKIP() << "unshare or ip was not found at configure time";
  }
  if (std::system(fmt::format("'{}' -n '{}' link add samara-v0 type veth peer name samara-v1 "
                              "2>/dev/null",
                              UNSHARE_PATH, IP_PATH)
                      .c_str()) != 0) {
    GTEST_SKIP() << "cannot make a network namespace with a veth pair here (needs root or user "
                    "namespaces, and the veth module)";
  }
  const std::string rig = std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml";
  const std::string json = (dir_ / "veth.json").string();
  const std::string setup = fmt::format(
      "'{0}' link set lo up && '{0}' link add samara-v0 type veth peer name samara-v1 && "
      "'{0}' addr add 10.213.0.1/24 dev samara-v0 && '{0}' link set samara-v0 up && "
      "'{0}' link set samara-v1 up && '{0}' route add 224.0.0.0/4 dev samara-v0",
      IP_PATH);
  CliRun r =
      Doctor(fmt::format("'{}' --json '{}' --url 'udpm://239.255.76.67:7667?ttl=0'", rig, json),
             fmt::format("'{}' -n sh -c \"{} && exec \\\"\\$0\\\" \\\"\\$@\\\"\"", UNSHARE_PATH,
                         setup));
  std::printf("%s", r.out.c_str());
  ASSERT_FALSE(Slurp(json).empty()) << r.out << r.err;
  auto j = nlohmann::json::parse(Slurp(json));
  const nlohmann::json* route = Find(j, "lcm", "route");
  ASSERT_NE(route, nullptr) << r.out;
  EXPECT_EQ(route->at("status"), "WARN") << route->dump();
  const std::string message = route->at("message").get<std::string>();
  EXPECT_NE(message.find("received on samara-v0"), std::string::npos) << message;
  EXPECT_NE(message.find("ip route add 224.0.0.0/4 dev lo"), std::string::npos) << message;
  EXPECT_NE(message.find("ip link set lo multicast on"), std::string::npos) << message;
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;  // a warning, not a failure
}

}  // namespace
}  // namespace samara
