// The `fusion` command line as a user meets it: every option is typed and checked before a
// command runs, and a bad command line exits 2 with a message naming the option and what it
// needs; --help of every command exits 0 and shows each option it takes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <string>
#include <vector>

#include "process.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kDemo = std::string(FUSION_SOURCE_DIR) + "/launch_configs/demo.yaml";

struct Outcome {
  int code = -1;
  std::string log;
};

Outcome run(const std::vector<std::string>& args, const std::string& tag) {
  std::vector<std::string> argv = {kFusion};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p(argv, "/tmp/fusion-cli-" + tag + "-" + std::to_string(getpid()) + ".log");
  const auto st = p.wait(20s);
  Outcome o;
  if (st && WIFEXITED(*st)) o.code = WEXITSTATUS(*st);
  o.log = p.log();
  return o;
}

struct Refused {
  std::vector<std::string> args;
  std::string message;  // what the user is told
};

}  // namespace

TEST(Cli, BadCommandLinesAreRefusedWithTheOptionNamed) {
  fusion::test::testDomain();
  const std::vector<Refused> cases = {
      {{"evaluate", "/tmp", "--skip", "abc"}, "--skip: must be a number >= 0, got 'abc'"},
      {{"evaluate", "/tmp", "--skip", "-1"}, "--skip: must be a number >= 0, got '-1'"},
      {{"topics", "--domain", "400"}, "--domain: must be an integer in 0..232, got '400'"},
      {{"topics", "--domain", "3x"}, "--domain: must be an integer in 0..232, got '3x'"},
      {{"echo", "demo/imu", "--count", "1.5"}, "--count: must be an integer"},
      {{"launch", kDemo, "--rejoin"}, "--rejoin requires --node"},
      {{"launch", kDemo, "--duration", "nan"}, "--duration: must be a number >= 0, got 'nan'"},
      {{"launch", kDemo, "--set", "domain"}, "--set: needs KEY=VALUE, got 'domain'"},
      {{"launch"}, "FILE is required"},
      {{"launch", kDemo, "--frobnicate"}, "--frobnicate"},
      {{"calibrate", "gyro", "/tmp", "--out", "x", "--reference-c", "-5"},
       "--reference-c requires --temperature"},
      {{"calibrate", "mag", "/tmp", "--out", "x", "--temperature"},
       "--temperature applies to gyro and accel, not mag"},
      {{"calibrate", "gyro", "/tmp", "--out", "x", "--field-ut", "50"},
       "--field-ut applies to mag, not gyro"},
      {{"calibrate", "compass", "/tmp", "--out", "x"}, "compass"},
      {{"evaluate", "/tmp", "--truth", "t.csv", "--align", "5,2"},
       "--align needs FROM,TO in s with 0 <= FROM < TO, got '5,2'"},
      {{"evaluate", "/tmp", "--align", "0,10"}, "--align requires --truth"},
      {{"evaluate", "/tmp", "--reference", "f.csv", "--truth", "t.csv"},
       "--truth excludes --reference"},
      {{"evaluate", "/tmp", "--reference", "f.csv", "--skip", "3"}, "--skip excludes --reference"},
      {{"evaluate", "/tmp", "--lever-arm", "1,2,3"}, "--lever-arm requires --reference"},
      {{"evaluate", "/nonexistent-run"}, "RUN_DIR: Directory does not exist: /nonexistent-run"},
      {{"security", "init", kDemo}, "--out is required"},
      {{"security", "init", kDemo, "--out", "/tmp/x", "--days", "0"},
       "--days: must be an integer in 1..36500, got '0'"},
      {{"topics", "--set", "domain=3"}, "--set requires --launch"},
      {{"components", "--markdown"}, "--markdown requires TYPE"},
      {{"components", "no_such_type"}, "unknown component type 'no_such_type'"},
      {{"frobnicate"}, "unknown command 'frobnicate'"},
      {{"mcap", "info", "/nonexistent.mcap"}, "FILE: File does not exist: /nonexistent.mcap"},
      {{"convert", kDemo, "/tmp/x.mcap", "--compression", "brotli"}, "--compression"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const Outcome o = run(c.args, "bad" + std::to_string(i++));
    std::string line;
    for (const auto& a : c.args)
      line += " " + a;
    EXPECT_EQ(o.code, 2) << "fusion" << line << "\n" << o.log;
    EXPECT_NE(o.log.find(c.message), std::string::npos) << "fusion" << line << "\n" << o.log;
  }
}

TEST(Cli, TheEnvironmentsDomainIsCheckedLikeTheOption) {
  const int domain = fusion::test::testDomain();
  ::setenv("FUSION_DOMAIN_ID", "abc", 1);
  const Outcome o = run({"topics", "--duration", "0.1"}, "env");
  EXPECT_EQ(o.code, 2) << o.log;
  EXPECT_NE(o.log.find("FUSION_DOMAIN_ID must be an integer in 0..232 (got 'abc')"),
            std::string::npos)
      << o.log;
  // The launch loader reads it through the same function: a located error, exit 2.
  const Outcome l = run({"check", kDemo}, "env-check");
  EXPECT_EQ(l.code, 2) << l.log;
  EXPECT_NE(l.log.find("FUSION_DOMAIN_ID"), std::string::npos) << l.log;
  ::setenv("FUSION_DOMAIN_ID", std::to_string(domain).c_str(), 1);
}

TEST(Cli, EveryCommandsHelpListsItsOptions) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"launch", {"FILE", "--node", "--rejoin", "--set", "--duration", "--idle"}},
      {"check", {"FILE", "--set"}},
      {"components", {"TYPE", "--markdown"}},
      {"topics", {"--domain", "--duration", "--launch", "--set"}},
      {"echo", {"TOPIC", "--domain", "--count", "--duration", "--wait", "--launch"}},
      {"evaluate",
       {"RUN_DIR", "--skip", "--truth", "--align", "--body-align", "--reference", "--lever-arm"}},
      {"calibrate", {"KIND", "LOG", "--out", "--temperature", "--reference-c", "--field-ut"}},
      {"allan", {"LOG", "--out"}},
      {"timing", {"LOG", "--imu", "--gnss"}},
      {"report", {"RUN_DIR", "--out"}},
      {"smooth", {"RUN_DIR"}},
      {"convert", {"IN", "OUT", "--vehicle", "--compression", "--no-ros2-view", "--force"}},
  };
  for (const auto& [cmd, options] : commands) {
    const Outcome o = run({cmd, "--help"}, "help-" + cmd);
    EXPECT_EQ(o.code, 0) << cmd << "\n" << o.log;
    EXPECT_NE(o.log.find("usage: fusion " + cmd), std::string::npos) << o.log;
    for (const auto& opt : options)
      EXPECT_NE(o.log.find(opt), std::string::npos) << cmd << " " << opt << "\n" << o.log;
  }
  const Outcome mi = run({"mcap", "info", "--help"}, "help-mcap");
  EXPECT_EQ(mi.code, 0);
  EXPECT_NE(mi.log.find("usage: fusion mcap info"), std::string::npos) << mi.log;
  const Outcome s = run({"security", "init", "--help"}, "help-security");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.log.find("usage: fusion security init"), std::string::npos) << s.log;
  const Outcome none = run({}, "none");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.log.find("Exit codes"), std::string::npos) << none.log;
}
