// nav_now end to end (components/nav_now): the master's delayed estimate carried to every IMU
// sample, on the clocked short drive (tests/launch/scenarios/short_drive_clocks.yaml, every
// stream on its own clock):
// - a fast replay in one process: as accurate and as consistent as the master at 100x its rate,
//   and byte-identical run to run (data-paced: fused estimates applied at IMU time T + 0.2 s);
// - the vehicle over four processes at 5x real time (demo_nodes.yaml): the real-time path;
// - no fused estimate at all (a wrong topic): a problem and exit code 3, not a silent empty run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "evaluate_table.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kSource = FUSION_SOURCE_DIR;
const std::string kScenario = kSource + "/tests/launch/scenarios/short_drive_clocks.yaml";

struct Launch {
  int code = -1;
  std::string log;
};

Launch run(const std::string& out, bool four, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {
      kFusion,
      "launch",
      kSource + (four ? "/launch_configs/demo_nodes.yaml" : "/launch_configs/demo.yaml"),
      "--duration",
      "120",
      "--idle",
      "2"};
  std::vector<std::string> sets = {"components.recorder.parameters.output_dir=" + out,
                                   "components.recorder.parameters.run_name=run",
                                   "components.recorder.parameters.record=master/nav,now/nav"};
  for (const char* s : {"imu", "mag", "gnss"}) {
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + kScenario);
    sets.push_back(std::string("components.") + s + ".parameters.speed=" + (four ? "5" : "0"));
  }
  for (const char* f : {"local_gnss", "local_mag", "centralized"})
    sets.push_back(std::string("components.") + f + ".parameters.alignment_s=8");
  sets.insert(sets.end(), extra.begin(), extra.end());
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  Process p(args, out + ".log");
  const auto st = p.wait(180s);
  Launch l;
  l.log = p.log();
  l.code = st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
  return l;
}

using Row = fusion::test::EvaluateRow;
std::map<std::string, Row> evaluate(const std::string& run) {
  return fusion::test::evaluateScores(run, 5);
}

void expectFollowsTheMaster(const std::map<std::string, Row>& t, const std::string& what) {
  ASSERT_TRUE(t.count("now") && t.count("master")) << what;
  const Row& n = t.at("now");
  const Row& m = t.at("master");
  std::printf("%s: nav_now %ld epochs %.3f m NEES %.2f; master %ld epochs %.3f m NEES %.2f\n",
              what.c_str(), n.epochs, n.hor, n.nees, m.epochs, m.hor, m.nees);
  EXPECT_GT(n.epochs, 9 * m.epochs) << what << ": recorded at 10 Hz (record_period_s), master 1 Hz";
  EXPECT_LE(n.hor, 1.3 * m.hor + 0.03) << what;
  EXPECT_LE(n.vel, 1.3 * m.vel + 0.01) << what;
  EXPECT_GT(n.nees, 1.0) << what << ": far too conservative";
  EXPECT_LT(n.nees, 12.0) << what << ": overconfident";
}

}  // namespace

TEST(NavNow, InAOneProcessReplayItIsAsGoodAsTheMasterAndByteIdentical) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-nav-now-" + std::to_string(getpid());
  fsys::remove_all(root);
  std::string first;
  for (int k = 0; k < 2; ++k) {
    const std::string out = root + "/one" + std::to_string(k);
    const Launch l = run(out, false);
    ASSERT_EQ(l.code, 0) << l.log;
    const std::string now = fusion::test::readFile(out + "/run/nav_now.csv");
    ASSERT_GT(now.size(), 1000u);
    if (k == 0) {
      first = now;
      expectFollowsTheMaster(evaluate(out + "/run"), "one process");
    } else {
      EXPECT_TRUE(now == first) << "nav_now differs between two identical replays";
    }
  }
  fsys::remove_all(root);
}

TEST(NavNow, OverFourProcessesInRealTimeItFollowsTheMaster) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-nav-now-four-" + std::to_string(getpid());
  fsys::remove_all(root);
  const Launch l = run(root, true);
  ASSERT_EQ(l.code, 0) << l.log;
  expectFollowsTheMaster(evaluate(root + "/run"), "four processes, 5x real time");
  fsys::remove_all(root);
}

TEST(NavNow, WithoutAnyFusedEstimateTheRunEndsLoudly) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-nav-now-none-" + std::to_string(getpid());
  fsys::remove_all(root);
  const Launch l = run(root, false, {"components.now.topics.fused=nobody/nav"});
  EXPECT_EQ(l.code, 3) << l.log;
  EXPECT_NE(l.log.find("problem: now: never published a state"), std::string::npos) << l.log;
  fsys::remove_all(root);
}
