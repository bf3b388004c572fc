// Bad input at the CLI: every identification and model command rejects a
// missing or empty file, a missing column, a non-number, a non-finite or
// physically impossible value and too few points with ONE line on stderr
// that names file, line and column, a non-zero exit, no crash (and, in the
// sanitizer build, no sanitizer report), and no --json file left behind.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test/apps/sysid/cli_runner.h"

namespace samara::testing {
namespace {

struct BadInput {
  const char* name;
  // Files written into the temp dir before the run: name, contents.
  std::vector<std::pair<std::string, std::string>> files;
  // Arguments; "@" is replaced by the temp dir.
  std::vector<std::string> args;
  // The stderr line must contain this ("@" = the temp dir).
  std::string message;
  // CLI11's own parse errors add a "Run with --help" line.
  bool parse_error = false;
};

const char kMotor[] = "u_m,current,omega\n1,0.5,1000\n2,0.9,2100\n3,1.4,3100\n1.5,0.6,1700\n";
const char kGoodMotorJson[] = R"({"k_m": 6.58e-4, "R_m": 0.87})";
const char kProp[] =
    "u_m,v_s,thrust\n1,0,0.02\n2,0,0.06\n3,0,0.11\n2,5,0.04\n2,10,0.01\n3,5,0.08\n";
const char kPoints[] =
    "config,wing,beta_deg,omega,thrust,torque\n"
    "A,w1,20,10,0.03,0.002\nA,w1,20,20,0.12,0.008\nA,w1,20,30,0.27,0.018\n";
const char kGeometry[] = "wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\n";
const char kCoeffs[] =
    "config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\nB,w1,30,3e-4,4e-5\nC,w1,50,3e-4,8e-5\n";
const char kPropJson[] =
    R"({"c1": 6.23e-8, "c2": 0.535, "c3": 2.32e-10, "kappa_p": 1.2, "radius": 0.02,
        "rho": 1.204, "k_m": 6.58e-4, "R_m": 0.87})";

std::vector<std::string> Motor(const char* file = "@/M.csv") {
  return {"sysid", "motor", "--input", file, "--json", "@/out.json"};
}
std::vector<std::string> Prop(std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"sysid", "prop", "--input", "@/P.csv", "--radius", "0.02",
                                   "--json", "@/out.json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
std::vector<std::string> Ctcq() {
  return {"sysid", "ctcq", "--points", "@/P.csv", "--json", "@/out.json", "--out", "@/C.csv"};
}
std::vector<std::string> Wing(std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"sysid", "wing", "--coeffs", "@/C.csv", "--geometry",
                                   "@/W.csv", "--json", "@/out.json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
std::vector<std::string> ModelProp(const char* u_m = "2", const char* v_s = "0") {
  return {"model", "prop", "--prop", "@/prop.json", "--u-m", u_m, "--v-s", v_s,
          "--json", "@/out.json"};
}
std::vector<std::string> ModelWing(const char* wing = "w1", const char* beta = "20",
                                   const char* cl0 = "0.1") {
  return {"model", "wing", "--geometry", "@/W.csv", "--wing", wing, "--beta-deg", beta,
          "--cl0", cl0, "--cl1", "1.7", "--cd0", "0.04", "--cd1", "1.1", "--json", "@/out.json"};
}

const std::vector<BadInput>& Cases() {
  static const std::vector<BadInput> cases = {
      // ---- motor
      {"MotorMissingFile", {}, Motor(), "@/M.csv: no such file"},
      {"MotorDirectory", {}, Motor("@"), "@: is a directory, not a file"},
      {"MotorEmptyFile", {{"M.csv", ""}}, Motor(), "M.csv: empty file (no header row)"},
      {"MotorCommentsOnly", {{"M.csv", "# nothing\n\n"}}, Motor(), "M.csv: empty file"},
      {"MotorHeaderOnly", {{"M.csv", "u_m,current,omega\n"}}, Motor(),
       "M.csv: no data rows after the header (line 1)"},
      {"MotorMissingColumn", {{"M.csv", "u_m,omega\n1,2\n"}}, Motor(),
       "M.csv: missing column 'current' (found: u_m, omega)"},
      {"MotorNotANumber", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n2,0.9,abc\n"}}, Motor(),
       "M.csv:3: column 'omega': 'abc' is not a number"},
      {"MotorNaN", {{"M.csv", "u_m,current,omega\n1,nan,1000\n2,0.9,2000\n"}}, Motor(),
       "M.csv:2: column 'current': 'nan' is not a finite number"},
      {"MotorInfiniteVoltage", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n-inf,0.9,2000\n"}},
       Motor(), "M.csv:3: column 'u_m': '-inf' is not a finite number"},
      {"MotorNegativeSpeed", {{"M.csv", "u_m,current,omega\n# c\n1,0.5,1000\n2,0.9,-5\n"}},
       Motor(), "M.csv:4: column 'omega': '-5' must not be negative"},
      {"MotorEmptyCell", {{"M.csv", "u_m,current,omega\n1,,1000\n"}}, Motor(),
       "M.csv:2: column 'current': empty value"},
      {"MotorRagged", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n2,0.9\n"}}, Motor(),
       "M.csv:3: 2 fields, but the header (line 1) has 3"},
      {"MotorUnclosedQuote", {{"M.csv", "u_m,current,omega\n1,\"0.5,1000\n"}}, Motor(),
       "M.csv:2: a quoted field is never closed"},
      {"MotorTooFewPoints", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n2,0.9,2000\n"}}, Motor(),
       "M.csv: 2 data rows; the motor fit (2 parameters) needs at least 3"},
      // (collinear u_m and current: cli_identification_test, exit 3)
      {"MotorJsonDirectoryMissing", {{"M.csv", kMotor}},
       {"sysid", "motor", "--input", "@/M.csv", "--json", "@/no/such/dir/out.json"},
       "@/no/such/dir/out.json: cannot create a file in '@/no/such/dir'"},
      // ---- tare
      {"TareNotANumber", {{"T.csv", "omega,torque\n2,-1e-4\n4,x\n"}},
       {"sysid", "tare", "--input", "@/T.csv", "--json", "@/out.json"},
       "T.csv:3: column 'torque': 'x' is not a number"},
      {"TareTooFewPoints", {{"T.csv", "omega,torque\n2,-1e-4\n"}},
       {"sysid", "tare", "--input", "@/T.csv", "--json", "@/out.json"},
       "T.csv: 1 data row; the platform-drag fit (1 parameter) needs at least 2"},
      {"TareAllSpeedsZero", {{"T.csv", "omega,torque\n0,0\n0,1e-5\n"}},
       {"sysid", "tare", "--input", "@/T.csv", "--json", "@/out.json"},
       "T.csv: every tare speed is zero"},
      // ---- ctcq
      {"CtcqMissingColumn", {{"P.csv", "config,wing,beta_deg,omega,thrust\nA,w,1,2,3\n"}}, Ctcq(),
       "P.csv: missing column 'torque' (found: config, wing, beta_deg, omega, thrust)"},
      {"CtcqNegativeSpeed",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,20,-10,0.1,0.01\n"}}, Ctcq(),
       "P.csv:2: column 'omega': '-10' must not be negative"},
      {"CtcqPitchOutOfRange",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,95,10,0.1,0.01\n"}}, Ctcq(),
       "P.csv:2: column 'beta_deg': pitch 95 deg is outside (-90, 90) deg"},
      {"CtcqOnePointConfig",
       {{"P.csv", std::string(kPoints) + "B,w1,30,10,0.05,0.003\n"}}, Ctcq(),
       "P.csv: config 'B' has 1 point (line 5); C_T and C_Q need at least 2 speeds"},
      {"CtcqConfigChangesWing",
       {{"P.csv", std::string(kPoints) + "A,w2,20,40,0.5,0.03\n"}}, Ctcq(),
       "P.csv:5: column 'wing': config 'A' is wing 'w1' on line 2, not 'w2'"},
      {"CtcqEmptyConfigName", {{"P.csv", std::string(kPoints) + ",w1,20,40,0.5,0.03\n"}}, Ctcq(),
       "P.csv:5: column 'config': empty value"},
      {"CtcqAllSpeedsZero",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,20,0,0,0\nA,w,20,0,0,0\n"}},
       Ctcq(), "P.csv: config 'A': every speed is zero"},
      // ---- wing
      {"WingMissingGeometry", {{"C.csv", kCoeffs}}, Wing(), "@/W.csv: no such file"},
      {"WingGeometryMissingChord", {{"C.csv", kCoeffs}, {"W.csv", "wing,r\nw1,0.03\n"}}, Wing(),
       "W.csv: missing column 'chord' (found: wing, r)"},
      {"WingGeometryNegativeChord",
       {{"C.csv", kCoeffs}, {"W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,0.18,-0.09\n"}}, Wing(),
       "W.csv:3: column 'chord': '-0.09' must not be negative"},
      {"WingGeometryNotIncreasing",
       {{"C.csv", kCoeffs}, {"W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,0.18,0.09\nw1,0.1,0.05\n"}},
       Wing(), "W.csv:4: column 'r': 0.1 m is not beyond the previous station (0.18 m)"},
      {"WingGeometryOneStation", {{"C.csv", kCoeffs}, {"W.csv", "wing,r,chord\nw1,0.03,0.04\n"}},
       Wing(), "W.csv:2: column 'wing': wing 'w1' has 1 station"},
      {"WingGeometryInterleaved",
       {{"C.csv", kCoeffs},
        {"W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,0.1,0.05\nw2,0.03,0.05\nw2,0.1,0.05\n"
                  "w1,0.18,0.09\n"}},
       Wing(), "W.csv:6: column 'wing': stations of wing 'w1' resume after another wing's "
               "(they started on line 2)"},
      {"WingUnknownWing",
       {{"C.csv", std::string(kCoeffs) + "D,w9,20,2e-4,2e-5\n"}, {"W.csv", kGeometry}}, Wing(),
       "C.csv:5: column 'wing': no wing 'w9' in @/W.csv (found: w1)"},
      {"WingTooFewConfigs",
       {{"C.csv", "config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\nB,w1,30,3e-4,4e-5\n"},
        {"W.csv", kGeometry}},
       Wing(), "C.csv: 2 data rows; the lift/drag fit (4 parameters, 2 residuals per "
               "configuration) needs at least 3"},
      {"WingNaNCoefficient",
       {{"C.csv", "config,wing,beta_deg,C_T,C_Q\nA,w1,10,NaN,1e-5\n"}, {"W.csv", kGeometry}},
       Wing(), "C.csv:2: column 'C_T': 'NaN' is not a finite number"},
      {"WingDuplicateConfig",
       {{"C.csv", std::string(kCoeffs) + "A,w1,20,2e-4,2e-5\n"}, {"W.csv", kGeometry}}, Wing(),
       "C.csv:5: column 'config': config 'A' appears twice (first on line 2)"},
      {"WingRhoZero", {{"C.csv", kCoeffs}, {"W.csv", kGeometry}}, Wing({"--rho", "0"}),
       "--rho: '0' must be positive", true},
      {"WingUnknownMethod", {{"C.csv", kCoeffs}, {"W.csv", kGeometry}},
       Wing({"--method", "simplex"}), "--method: Check simplex value in {", true},
      // ---- prop
      {"PropRadiusZero", {{"P.csv", kProp}, {"m.json", kGoodMotorJson}},
       {"sysid", "prop", "--input", "@/P.csv", "--motor", "@/m.json", "--radius", "0"},
       "--radius: '0' must be positive", true},
      {"PropRadiusNegative", {{"P.csv", kProp}},
       {"sysid", "prop", "--input", "@/P.csv", "--radius", "-0.02"},
       "--radius: '-0.02' must be positive", true},
      {"PropRadiusNaN", {{"P.csv", kProp}}, {"sysid", "prop", "--input", "@/P.csv", "--radius", "nan"},
       "--radius: 'nan' is not a finite number", true},
      {"PropRadiusMissing", {{"P.csv", kProp}}, {"sysid", "prop", "--input", "@/P.csv"},
       "--radius is required", true},
      {"PropMotorJsonMissing", {{"P.csv", kProp}}, Prop({"--motor", "@/m.json"}),
       "@/m.json: no such file"},
      {"PropMotorJsonInvalid", {{"P.csv", kProp}, {"m.json", "{\"k_m\": 6.58e-4,\n"}},
       Prop({"--motor", "@/m.json"}), "m.json: not valid JSON: parse error at line 2"},
      {"PropMotorJsonNotObject", {{"P.csv", kProp}, {"m.json", "[1, 2]"}},
       Prop({"--motor", "@/m.json"}), "m.json: expected a JSON object {...}, found array"},
      {"PropMotorJsonMissingKey", {{"P.csv", kProp}, {"m.json", "{\"k_m\": 6.58e-4}"}},
       Prop({"--motor", "@/m.json"}),
       "m.json: missing key 'R_m' (expected the JSON that `samara sysid motor --json` writes)"},
      {"PropMotorJsonNegative", {{"P.csv", kProp}, {"m.json", "{\"k_m\": 6.58e-4, \"R_m\": -1}"}},
       Prop({"--motor", "@/m.json"}), "m.json: key 'R_m' must be positive, found -1"},
      {"PropMotorJsonString", {{"P.csv", kProp}, {"m.json", "{\"k_m\": \"x\", \"R_m\": 1}"}},
       Prop({"--motor", "@/m.json"}), "m.json: key 'k_m' must be a number, found string"},
      {"PropZeroVoltage",
       {{"P.csv", "u_m,v_s,thrust\n1,0,0.02\n0,0,0\n"}, {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}), "P.csv:3: column 'u_m': '0' must be positive"},
      {"PropNegativeFreeStream",
       {{"P.csv", "u_m,v_s,thrust\n1,-2,0.02\n"}, {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}), "P.csv:2: column 'v_s': '-2' must not be negative"},
      {"PropTooFewPoints",
       {{"P.csv", "u_m,v_s,thrust\n1,0,0.02\n2,0,0.06\n3,0,0.11\n2,5,0.04\n"},
        {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}),
       "P.csv: 4 data rows; the motor-driven propeller fit (4 parameters) needs at least 5"},
      {"PropWithoutMotorNeedsOmega", {{"P.csv", kProp}}, Prop(),
       "P.csv: missing column 'omega' (found: u_m, v_s, thrust) (without --motor the columns "
       "are omega,v_s,thrust[,torque]; pass --motor motor.json"},
      {"PropWithMotorNeedsVoltage",
       {{"P.csv", "omega,v_s,thrust\n1000,0,0.02\n"}, {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}),
       "P.csv: missing column 'u_m' (found: omega, v_s, thrust) (with --motor the columns are "
       "u_m,v_s,thrust[,omega])"},
      {"PropZeroSpeed", {{"P.csv", "omega,v_s,thrust\n1000,0,0.02\n0,0,0\n"}}, Prop(),
       "P.csv:3: column 'omega': '0' must be positive"},
      {"PropTooFewPointsNoMotor", {{"P.csv", "omega,v_s,thrust\n1000,0,0.02\n1500,0,0.05\n"}},
       Prop(), "P.csv: 2 data rows; the propeller fit (2 parameters) needs at least 3"},
      // ---- finite but absurd values (issue 8 §2): one line naming
      // file:line, the column, the value and the plausible range
      {"CtcqHugeSpeed",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,20,10,0.1,0.01\nA,w,20,1e308,0.1,0.01\n"}},
       Ctcq(), "P.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range 0 to 20000 rad/s"},
      {"CtcqHugeThrust",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,20,10,1e308,0.01\nA,w,20,20,0.1,0.01\n"}},
       Ctcq(), "P.csv:2: column 'thrust': 1e+308 N is outside the plausible range -1000 to 1000 N"},
      {"CtcqHugeTorque",
       {{"P.csv", "config,wing,beta_deg,omega,thrust,torque\nA,w,20,10,0.1,-1e300\nA,w,20,20,0.1,0.01\n"}},
       Ctcq(), "P.csv:2: column 'torque': -1e+300 N·m is outside the plausible range -100 to 100 N·m"},
      {"MotorHugeSpeed", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n2,0.9,1e308\n3,1.4,3100\n"}},
       Motor(), "M.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range"},
      {"MotorHugeCurrent", {{"M.csv", "u_m,current,omega\n1,0.5,1000\n2,1e200,2000\n3,1.4,3100\n"}},
       Motor(), "M.csv:3: column 'current': 1e+200 A is outside the plausible range -100 to 100 A"},
      {"MotorHugeVoltage", {{"M.csv", "u_m,current,omega\n1e5,0.5,1000\n2,0.9,2000\n3,1.4,3100\n"}},
       Motor(), "M.csv:2: column 'u_m': 100000 V is outside the plausible range -100 to 100 V"},
      {"TareHugeSpeed", {{"T.csv", "omega,torque\n2,-1e-4\n1e308,-2e-4\n"}},
       {"sysid", "tare", "--input", "@/T.csv", "--json", "@/out.json"},
       "T.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range"},
      {"TareHugeTorque", {{"T.csv", "omega,torque\n2,-1e-4\n4,1e308\n"}},
       {"sysid", "tare", "--input", "@/T.csv", "--json", "@/out.json"},
       "T.csv:3: column 'torque': 1e+308 N·m is outside the plausible range"},
      {"PropHugeThrust",
       {{"P.csv", "u_m,v_s,thrust\n1,0,0.02\n2,0,1e308\n3,0,0.11\n2,5,0.04\n2,10,0.01\n"},
        {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}), "P.csv:3: column 'thrust': 1e+308 N is outside the plausible range"},
      {"PropHugeFreeStream",
       {{"P.csv", "u_m,v_s,thrust\n1,0,0.02\n2,1e308,0.06\n3,0,0.11\n2,5,0.04\n2,10,0.01\n"},
        {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}), "P.csv:3: column 'v_s': 1e+308 m/s is outside the plausible range 0 to 100 m/s"},
      {"PropHugeMeasuredSpeed",
       {{"P.csv", "u_m,v_s,thrust,omega\n1,0,0.02,500\n2,0,0.06,1e308\n3,0,0.11,1500\n2,5,0.04,900\n2,10,0.01,950\n"},
        {"m.json", kGoodMotorJson}},
       Prop({"--motor", "@/m.json"}), "P.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range"},
      {"PropNoMotorHugeSpeed", {{"P.csv", "omega,v_s,thrust\n1000,0,0.02\n1e308,0,0.05\n2000,0,0.08\n"}},
       Prop(), "P.csv:3: column 'omega': 1e+308 rad/s is outside the plausible range"},
      {"PropNoMotorHugeTorque",
       {{"P.csv", "omega,v_s,thrust,torque\n1000,0,0.02,1e-4\n1500,0,0.05,1e308\n2000,0,0.08,4e-4\n"}},
       Prop(), "P.csv:3: column 'torque': 1e+308 N·m is outside the plausible range"},
      {"PropMotorJsonHugeConstant", {{"P.csv", kProp}, {"m.json", "{\"k_m\": 1e308, \"R_m\": 0.87}"}},
       Prop({"--motor", "@/m.json"}),
       "m.json: key 'k_m': 1e+308 V·s/rad is outside the plausible range 0 to 10 V·s/rad"},
      {"PropRadiusHuge", {{"P.csv", kProp}}, Prop({"--radius", "1e308"}),
       "--radius: 1e+308 m is outside the plausible range 0 to 10 m", true},
      {"WingGeometryHugeRadius",
       {{"C.csv", kCoeffs}, {"W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,1e308,0.09\n"}}, Wing(),
       "W.csv:3: column 'r': 1e+308 m is outside the plausible range 0 to 10 m"},
      {"WingGeometryHugeChord",
       {{"C.csv", kCoeffs}, {"W.csv", "wing,r,chord\nw1,0.03,1e308\nw1,0.18,0.09\n"}}, Wing(),
       "W.csv:2: column 'chord': 1e+308 m is outside the plausible range 0 to 10 m"},
      {"WingHugeCoefficient",
       {{"C.csv", "config,wing,beta_deg,C_T,C_Q\nA,w1,10,1e-4,1e-5\nB,w1,30,1e308,4e-5\nC,w1,50,3e-4,8e-5\n"},
        {"W.csv", kGeometry}},
       Wing(), "C.csv:3: column 'C_T': 1e+308 N·s² is outside the plausible range -10 to 10 N·s²"},
      {"WingNegativeStandardError",
       {{"C.csv", "config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se\nA,w1,10,1e-4,1e-7,1e-5,-1e-8\n"
                  "B,w1,30,3e-4,1e-7,4e-5,1e-8\nC,w1,50,3e-4,1e-7,8e-5,1e-8\n"},
        {"W.csv", kGeometry}},
       Wing(), "C.csv:2: column 'C_Q_se': '-1e-8' must not be negative"},
      {"WingHugeStandardError",
       {{"C.csv", "config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se\nA,w1,10,1e-4,1e300,1e-5,1e-8\n"
                  "B,w1,30,3e-4,1e-7,4e-5,1e-8\nC,w1,50,3e-4,1e-7,8e-5,1e-8\n"},
        {"W.csv", kGeometry}},
       Wing(), "C.csv:2: column 'C_T_se': 1e+300 N·s² is outside the plausible range 0 to 10 N·s²"},
      {"WingRhoHuge", {{"C.csv", kCoeffs}, {"W.csv", kGeometry}}, Wing({"--rho", "1e308"}),
       "--rho: 1e+308 kg/m³ is outside the plausible range 0 to 20 kg/m³", true},
      {"ModelPropJsonHugeCoefficient",
       {{"prop.json", R"({"c1": 1e308, "c2": 0.535, "c3": 2.32e-10, "kappa_p": 1.2, "radius": 0.02,
                          "rho": 1.204, "k_m": 6.58e-4, "R_m": 0.87})"}},
       ModelProp(), "prop.json: key 'c1': 1e+308 N·s² is outside the plausible range 0 to 1000 N·s²"},
      {"ModelPropHugeVoltage", {{"prop.json", kPropJson}}, ModelProp("1e308"),
       "--u-m: 1e+308 V is outside the plausible range -100 to 100 V", true},
      {"ModelWingHugeCoefficient", {{"W.csv", kGeometry}}, ModelWing("w1", "20", "1e308"),
       "--cl0: 1e+308 - is outside the plausible range -10 to 10 -", true},
      {"ModelWingLiftDragJsonHuge",
       {{"W.csv", kGeometry},
        {"w.json", R"({"C_L0": 0.1, "C_L1": 1e308, "C_D0": 0.04, "C_D1": 1.1, "rho": 1.204})"}},
       {"model", "wing", "--geometry", "@/W.csv", "--wing", "w1", "--beta-deg", "20",
        "--lift-drag", "@/w.json", "--json", "@/out.json"},
       "w.json: key 'C_L1': 1e+308 - is outside the plausible range -10 to 10 -"},
      // ---- model prop
      {"ModelPropMissingFile", {}, ModelProp(), "@/prop.json: no such file"},
      {"ModelPropMissingKey", {{"prop.json", R"({"c1": 6.23e-8, "c2": 0.535, "radius": 0.02})"}},
       ModelProp(), "prop.json: missing key 'c3' (the propeller was fitted to thrust only"},
      {"ModelPropMissingRadius",
       {{"prop.json", R"({"c1": 6.23e-8, "c2": 0.535, "c3": 2e-10, "kappa_p": 1.2})"}},
       ModelProp(), "prop.json: missing key 'radius'"},
      {"ModelPropEmptyFile", {{"prop.json", ""}}, ModelProp(),
       "prop.json: not valid JSON: parse error at line 1, column 1"},
      {"ModelPropHugeNumber", {{"prop.json", R"({"c1": 1e999})"}}, ModelProp(),
       "prop.json: not valid JSON"},
      {"ModelPropZeroVoltage", {{"prop.json", kPropJson}}, ModelProp("0"),
       "--u-m: '0' must be positive", true},
      {"ModelPropNegativeFreeStream", {{"prop.json", kPropJson}}, ModelProp("2", "-1"),
       "--v-s: '-1' must not be negative", true},
      {"ModelPropVoltageNotANumber", {{"prop.json", kPropJson}}, ModelProp("two"),
       "--u-m: 'two' is not a number", true},
      // ---- model wing
      {"ModelWingUnknownWing", {{"W.csv", kGeometry}}, ModelWing("w7"),
       "@/W.csv: no wing 'w7' (found: w1)"},
      {"ModelWingPitch90", {{"W.csv", kGeometry}}, ModelWing("w1", "90"),
       "--beta-deg: '90' is not strictly between -90 and 90", true},
      {"ModelWingNaNCoefficient", {{"W.csv", kGeometry}}, ModelWing("w1", "20", "nan"),
       "--cl0: 'nan' is not a finite number", true},
      {"ModelWingGeometryNotANumber", {{"W.csv", "wing,r,chord\nw1,0.03,0.04\nw1,tip,0.09\n"}},
       ModelWing(), "W.csv:3: column 'r': 'tip' is not a number"},
  };
  return cases;
}

std::string Expand(std::string text, const std::string& dir) {
  for (std::size_t at = text.find('@'); at != std::string::npos; at = text.find('@', at + dir.size())) {
    text.replace(at, 1, dir);
  }
  return text;
}

class CliBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInputTest, OneClearMessageAndNonZeroExit) {
  const BadInput& c = GetParam();
  TempDir dir;
  for (const auto& [name, contents] : c.files) dir.Write(name, contents);
  std::vector<std::string> args;
  for (const std::string& a : c.args) args.push_back(Expand(a, dir.path()));
  const CliRun run = RunCli(args, dir);
  EXPECT_NE(run.exit_code, -1) << "crashed:\n" << run.err;
  EXPECT_NE(run.exit_code, 0) << run.out;
  const std::vector<std::string> lines = Lines(run.err);
  ASSERT_FALSE(lines.empty());
  const std::string expected = Expand(c.message, dir.path());
  EXPECT_NE(lines[0].find(expected), std::string::npos)
      << "stderr: " << run.err << "\nexpected to contain: " << expected;
  if (c.parse_error) {
    EXPECT_LE(lines.size(), 2u) << run.err;
  } else {
    EXPECT_EQ(lines.size(), 1u) << run.err;
    EXPECT_EQ(lines[0].rfind("samara: ", 0), 0u) << run.err;
  }
  EXPECT_EQ(run.err.find("Sanitizer"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("runtime error"), std::string::npos) << run.err;
  // A failed command leaves no output file, whole or half.
  EXPECT_FALSE(std::filesystem::exists(dir.File("out.json")));
  if (c.args[1] == "ctcq") EXPECT_FALSE(std::filesystem::exists(dir.File("C.csv")));
}

INSTANTIATE_TEST_SUITE_P(AllCommands, CliBadInputTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<BadInput>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace samara::testing
