// The time contract (docs/DESIGN.md) end to end, on the default vehicle's components with every
// sensor on its own clock (tests/launch/scenarios/short_drive_clocks.yaml: IMU +0.37 ms, GNSS
// +3.7 ms +- 1 ms, magnetometer +1.3 ms +- 2 ms; 60 s):
// - 10 fast replays in one process (launch_configs/demo.yaml) and 10 split over four processes
//   (launch_configs/demo_nodes.yaml), all as fast as they go, in no-reset and in
//   fusion-reset mode: every estimator's
//   output is byte-identical across all 20 runs of a mode, and the master fuses both locals;
// - runs that produce nothing end loudly: a filter that never aligns, a master that never fuses,
//   a local never fused and an estimate file left empty each give a `problem:` line and exit 3,
//   and `fusion evaluate` exits 3 for an estimator with no epoch.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>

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

// The command line of one run of the default vehicle on the clocked short drive; `four` splits it
// over four processes; `node` starts one node of that split only.
std::vector<std::string> launchArgs(const std::string& out, const std::string& mode, bool four,
                                    const std::vector<std::string>& extra = {},
                                    const std::string& node = "") {
  std::vector<std::string> args = {
      kFusion,
      "launch",
      kSource + (four ? "/launch_configs/demo_nodes.yaml" : "/launch_configs/demo.yaml"),
      "--duration",
      node.empty() ? "120" : "150",  // a node alone: bounded, but a late one may need long
      "--idle",
      "2"};
  if (!node.empty()) {
    args.push_back("--node");
    args.push_back(node);
  }
  // Only what is compared is recorded: the raw and synchronized streams at 160 Hz were the largest
  // load on the master's process, where a loaded machine made four-process runs lose samples.
  std::vector<std::string> sets = {"components.recorder.parameters.output_dir=" + out,
                                   "components.recorder.parameters.run_name=run",
                                   "components.recorder.parameters.record=master/nav,"
                                   "master/health,local_gnss/nav,local_mag/nav,centralized/nav",
                                   "components.master.parameters.mode=" + mode};
  // A whole launch, in one process or four: as fast as it goes, lossless by flow control and
  // the runtime's backpressure, with the synchronizer's default wait. One node started by itself
  // (a late process): 5x real time, so that the others do not wait for it to come up.
  for (const char* s : {"imu", "mag", "gnss"}) {
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + kScenario);
    sets.push_back(std::string("components.") + s +
                   ".parameters.speed=" + (node.empty() ? "0" : "5"));
  }
  for (const char* f : {"local_gnss", "local_mag", "centralized"})
    sets.push_back(std::string("components.") + f + ".parameters.alignment_s=8");
  sets.insert(sets.end(), extra.begin(), extra.end());
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return args;
}

Launch run(const std::string& out, const std::string& mode, bool four,
           const std::vector<std::string>& extra = {}) {
  Process p(launchArgs(out, mode, four, extra), out + ".log");
  const auto st = p.wait(180s);
  Launch l;
  l.log = p.log();
  l.code = st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
  return l;
}

// Every estimate of a run, and the master's decisions (health without its CPU column).
std::string outputs(const std::string& dir) {
  std::string all;
  for (const char* f : {"nav_master", "nav_local_gnss", "nav_local_mag", "nav_centralized"})
    all += std::string(f) + "\n" + fusion::test::readFile(dir + "/" + f + ".csv");
  std::istringstream h(fusion::test::readFile(dir + "/health_master.csv"));
  std::string line;
  while (std::getline(h, line))
    all += line.substr(0, line.rfind(',')) + "\n";
  return all;
}

void repeatedRunsAreByteIdentical(const std::string& mode) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-timecontract-" + mode + "-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  std::string reference;
  for (int k = 0; k < 20; ++k) {
    const bool four = k % 2 == 1;  // alternate the layouts
    const std::string out = root + "/" + std::to_string(k);
    const Launch l = run(out, mode, four);
    ASSERT_EQ(l.code, 0) << l.log;
    const std::string o = outputs(out + "/run");
    if (k == 0) {
      reference = o;
      // The master fused both locals once they were aligned, at exact grid times.
      const std::string h = fusion::test::readFile(out + "/run/health_master.csv");
      EXPECT_NE(h.find("\n20000000000,0,"), std::string::npos) << h.substr(0, 2000);
      EXPECT_GT(std::count(o.begin(), o.end(), '\n'), 1500);  // 3 x 10 Hz x 52 s + master
    }
    ASSERT_EQ(o, reference) << mode << " run " << k << (four ? " (four processes)" : "")
                            << " differs from run 0 (one process)";
    // Every node ended with its data, the end travelling down the vehicle (Node::complete),
    // not after 2 s of silence each; and the estimates above are still complete.
    const std::regex through(R"(\[demo/[a-z_]+\] the data is through)");
    const auto ended = std::distance(std::sregex_iterator(l.log.begin(), l.log.end(), through),
                                     std::sregex_iterator());
    EXPECT_EQ(ended, four ? 4 : 1) << l.log;
    std::printf("%s run %2d (%s): identical\n", mode.c_str(), k,
                four ? "4 processes" : "1 process");
    std::fflush(stdout);
  }
  fsys::remove_all(root);
}

}  // namespace

TEST(TimeContract, NoResetRunsAreByteIdenticalInOneAndFourProcessesWithOffsetClocks) {
  repeatedRunsAreByteIdentical("no_reset");
}

TEST(TimeContract, FusionResetRunsAreByteIdenticalInOneAndFourProcessesWithOffsetClocks) {
  repeatedRunsAreByteIdentical("fusion_reset");
}

// The master's process (master, centralized) comes up 3 s after the others,
// which already stream at 5x: its readers still get every stream from its first sample
// (transient_local in demo_nodes.yaml), so its estimates are those of the one-process run.
// Volatile, the centralized filter missed the first 15 s of data and never aligned (a CI run
// once saw it miss fewer and align on other samples). On a loaded machine the late process
// catches up slowly (DDS repairs its history in bursts): twice in CI the early processes ended
// first and their writers, deleted, took the samples not yet acknowledged with them (the
// centralized filter had 303 of 520 epochs; nav_now's IMU stopped at 12 s). A node now waits,
// bounded, for its readers' acknowledgments before it finishes (Node::unacknowledged).
TEST(TimeContract, AProcessThatStartsLateStillGetsEveryStreamFromItsStart) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-late-" + std::to_string(getpid());
  fsys::remove_all(root);
  const Launch one = run(root + "/one", "no_reset", false);
  ASSERT_EQ(one.code, 0) << one.log;
  std::vector<std::unique_ptr<Process>> early;
  for (const char* n : {"sensors", "local_gnss", "local_mag"})
    early.push_back(std::make_unique<Process>(launchArgs(root + "/late", "no_reset", true, {}, n),
                                              root + "/late-" + n + ".log"));
  std::this_thread::sleep_for(3s);
  Process master(launchArgs(root + "/late", "no_reset", true, {}, "master"),
                 root + "/late-master.log");
  const auto st = master.wait(180s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << master.log();
  // The early processes finished only once the late one had acknowledged all they wrote (a
  // writer deleted earlier takes its unacknowledged samples with it): none lost any.
  for (auto& p : early) {
    const auto e = p->wait(60s);
    EXPECT_TRUE(e && WIFEXITED(*e) && WEXITSTATUS(*e) == 0) << p->log();
    EXPECT_EQ(p->log().find("had not acknowledged"), std::string::npos) << p->log();
    EXPECT_EQ(p->log().find("never acknowledged"), std::string::npos) << p->log();
  }
  EXPECT_EQ(outputs(root + "/late/run"), outputs(root + "/one/run"))
      << "a late process's estimates differ from the one-process run";
  fsys::remove_all(root);
}

TEST(TimeContract, ALocalThatNeverAlignsEndsTheRunLoudly) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-silent-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  // local_mag's stillness limit on the mean rate is below the Earth's rate: it can never align.
  const Launch l = run(root + "/a", "no_reset", false,
                       {"components.local_mag.parameters.still_max_mean_rate_radps=0.000001"});
  EXPECT_EQ(l.code, 3) << l.log;
  EXPECT_NE(l.log.find("problem: local_mag: never aligned: longest still run 0.0 s"),
            std::string::npos)
      << l.log;
  EXPECT_NE(l.log.find("still_max_mean_rate_radps 1e-06"), std::string::npos);
  EXPECT_NE(l.log.find("problem: master: local_mag was never fused: no estimate"),
            std::string::npos)
      << l.log;
  EXPECT_NE(l.log.find("problem: recorder: nav_local_mag.csv is empty"), std::string::npos)
      << l.log;
  EXPECT_NE(l.log.find("done, with lasting problems (exit code 3)"), std::string::npos);
  // The rest of the vehicle worked; evaluate scores it and exits 3 for the empty estimator.
  Process ev({kFusion, "evaluate", root + "/a/run"}, root + "/evaluate.log");
  const auto st = ev.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st));
  EXPECT_EQ(WEXITSTATUS(*st), 3) << ev.log();
  EXPECT_NE(ev.log().find("problem: estimator local_mag has no epoch"), std::string::npos)
      << ev.log();
  EXPECT_NE(ev.log().find("master "), std::string::npos);

  // Neither local aligns (no GNSS fix ever comes, so none has a position): the master never
  // fuses.
  const Launch n =
      run(root + "/b", "fusion_reset", false, {"components.sync.parameters.streams=imu,mag"});
  EXPECT_EQ(n.code, 3) << n.log;
  EXPECT_NE(n.log.find("problem: master: never fused:"), std::string::npos) << n.log;
  EXPECT_NE(n.log.find("waiting for a first GNSS fix"), std::string::npos) << n.log;
  fsys::remove_all(root);
}
