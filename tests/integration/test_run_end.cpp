// An end is decided by the data, or it is a problem. No node finishes because wall time passed
// while its inputs' writers are alive (a long GNSS outage, a stopped process); a node whose input's
// writer vanished without an end of stream ends with a problem line naming it and exit code 3; a
// replay that delivers nothing, a compass that never gives a heading, end by themselves, loudly.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kLaunchDir = FUSION_TEST_LAUNCH_DIR;
const std::string kSource = FUSION_SOURCE_DIR;

// The stamps (first column) of a recorded file.
std::vector<int64_t> stamps(const std::string& file) {
  std::vector<int64_t> out;
  std::ifstream f(file);
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line))
    out.push_back(std::stoll(line.substr(0, line.find(','))));
  return out;
}

int exitCode(const std::optional<int>& st) {
  return st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1;
}

}  // namespace

// The README's case: nodes split over processes at real time (here 2x), the synchronizer waiting
// out a GNSS outage (5 s of data, 2.5 s of wall time) for up to max_wait_ms = 3 s, and an idle
// time of 1 s. Every node used to "finish" in the outage; now the vehicle runs to the end of its
// data, because the writers of the nodes' inputs were alive all along.
TEST(RunEnd, AGnssOutageLongerThanTheIdleTimeEndsNoNode) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-run-end-outage-" + std::to_string(getpid());
  fsys::remove_all(root);
  Process launch({kFusion, "launch", kLaunchDir + "/federated_nodes.yaml", "--duration", "90",
                  "--idle", "1", "--set", "components.sync.parameters.max_wait_ms=3000", "--set",
                  "components.recorder.parameters.output_dir=" + root, "--set",
                  "components.recorder.parameters.record=master/nav,local_gnss/nav,local_mag/nav"},
                 root + ".log");
  const auto st = launch.wait(120s);
  ASSERT_TRUE(st) << launch.log();
  EXPECT_EQ(exitCode(st), 0) << launch.log();
  for (const char* est : {"master", "local_gnss", "local_mag"}) {
    const auto t = stamps(root + "/fed/nav_" + std::string(est) + ".csv");
    ASSERT_FALSE(t.empty()) << est << "\n" << launch.log();
    EXPECT_GE(t.back(), est == std::string("master") ? 55'000'000'000 : 59'000'000'000)
        << est << " ended before the end of the data\n"
        << launch.log();
  }
  EXPECT_EQ(launch.log().find("no sample written or received for 1 s"), std::string::npos);
  if (!HasFailure()) fsys::remove_all(root);
}

// A local filter's process stopped (SIGSTOP) for 6 s of wall time, three times the idle time,
// then continued. Its node used to finish at once on SIGCONT ("no sample for 6 s"), or the master
// and the other local finished while it was stopped; now the vehicle waits for it (the master
// warns) and runs to the end of the data with both locals fused at the end.
TEST(RunEnd, AStoppedProcessIsWaitedForAndTheVehicleRunsToTheEndOfItsData) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-run-end-stopped-" + std::to_string(getpid());
  fsys::remove_all(root);
  Process launch(
      {kFusion, "launch", kLaunchDir + "/federated_nodes.yaml", "--duration", "90", "--idle", "2",
       "--set", "components.recorder.parameters.output_dir=" + root, "--set",
       "components.recorder.parameters.record=master/nav,master/health,local_gnss/nav,"
       "local_mag/nav"},
      root + ".log");
  const auto pid = launch.waitForLog("started node mag_filter \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(pid) << launch.log();
  ASSERT_TRUE(launch.waitForLog("aligned at t = 8", 30s)) << launch.log();
  std::this_thread::sleep_for(2s);
  ASSERT_EQ(kill(std::stoi(*pid), SIGSTOP), 0);
  std::this_thread::sleep_for(6s);
  ASSERT_EQ(kill(std::stoi(*pid), SIGCONT), 0);
  const auto st = launch.wait(120s);
  ASSERT_TRUE(st) << launch.log();
  const std::string log = launch.log();
  EXPECT_EQ(exitCode(st), 0) << log;
  // The stopped node ended with its data, not on the wall time it was stopped for.
  EXPECT_NE(log.find("[fed/mag_filter] the data is through"), std::string::npos) << log;
  for (const char* est : {"master", "local_gnss", "local_mag"}) {
    const auto t = stamps(root + "/fed/nav_" + std::string(est) + ".csv");
    ASSERT_FALSE(t.empty()) << est;
    EXPECT_GE(t.back(), est == std::string("master") ? 55'000'000'000 : 59'000'000'000)
        << est << " ended before the end of the data\n"
        << log;
  }
  // Both locals fused at the end: the master's last health status is 0.
  std::ifstream h(root + "/fed/health_master.csv");
  std::string line, last;
  while (std::getline(h, line))
    last = line;
  EXPECT_EQ(last.substr(last.find(',') + 1, 1), "0") << "status ok: " << last;
  if (!HasFailure()) fsys::remove_all(root);
}

// A vehicle spread over processes started one by one (as on several hosts: no supervisor), its
// sensors' node killed with SIGKILL mid-run: the nodes it fed do not "finish" on it, they end with
// a problem line naming the input whose writer vanished, and exit code 3; and they pass the cut
// on as a cut, so the master they feed ends the same way instead of taking it for the end.
TEST(RunEnd, ANodeWhoseInputsWriterVanishedEndsWithAProblemNamingIt) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-run-end-killed-" + std::to_string(getpid());
  fsys::remove_all(root);
  auto node = [&](const std::string& n) {
    return std::vector<std::string>{kFusion,
                                    "launch",
                                    kLaunchDir + "/federated_nodes.yaml",
                                    "--node",
                                    n,
                                    "--idle",
                                    "2",
                                    "--duration",
                                    "120",
                                    "--set",
                                    "components.recorder.parameters.output_dir=" + root};
  };
  Process master(node("master"), root + "-master.log");
  Process gnss(node("gnss_filter"), root + "-gnss.log");
  Process mag(node("mag_filter"), root + "-mag.log");
  Process sensors(node("sensors"), root + "-sensors.log");
  ASSERT_TRUE(gnss.waitForLog("aligned at t = 8", 40s)) << gnss.log();
  std::this_thread::sleep_for(3s);
  sensors.signal(SIGKILL);
  // The lease of the killed participant expires (Fast DDS: 20 s), then the idle time.
  const auto g = gnss.wait(60s);
  const auto m = mag.wait(20s);
  ASSERT_TRUE(g && m) << gnss.log();
  for (Process* p : {&gnss, &mag}) {
    const std::string log = p->log();
    EXPECT_NE(log.find("problem: input "), std::string::npos) << log;
    EXPECT_NE(log.find("<- fed/sync: its writer vanished without an end of stream"),
              std::string::npos)
        << log;
  }
  EXPECT_EQ(exitCode(g), 3) << gnss.log();
  EXPECT_EQ(exitCode(m), 3) << mag.log();
  const auto ms = master.wait(60s);
  ASSERT_TRUE(ms) << master.log();
  EXPECT_EQ(exitCode(ms), 3) << master.log();
  EXPECT_NE(master.log().find("<- fed/local_gnss/nav"), std::string::npos) << master.log();
  EXPECT_NE(master.log().find("its writer vanished without an end of stream"), std::string::npos)
      << master.log();
  if (!HasFailure()) fsys::remove_all(root);
}

// A replay whose every row is refused: it used to run until --duration (its node never idle, as
// nothing was ever written); now it ends by itself, at the end of its file, with the replay's
// problem and exit code 3.
TEST(RunEnd, AReplayWhoseEveryRowIsRefusedEndsByItselfWithAProblem) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-run-end-refused-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  {
    std::ofstream f(root + "/imu.csv");
    f << "t_s,gx,gy,gz,ax,ay,az\n";
    for (int i = 0; i < 500; ++i)
      f << i * 0.01 << ",bad,0,0,0,0,-9.8\n";
  }
  {
    std::ofstream f(root + "/launch.yaml");
    f << "vehicle: refused\ncomponents:\n  imu: {type: imu, parameters: {source: replay, file: "
      << root << "/imu.csv, columns: {time: t_s, gyro_x: gx, gyro_y: gy, gyro_z: gz, accel_x: "
      << "ax, accel_y: ay, accel_z: az}, time_unit: s, speed: 0}}\n"
      << "  sync: {type: synchronizer, parameters: {streams: imu}}\n"
      << "  recorder: {type: recorder, parameters: {record: imu, output_dir: " << root
      << ", run_name: r}}\nnodes:\n  all: {components: [imu, sync, recorder]}\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  Process launch({kFusion, "launch", root + "/launch.yaml", "--idle", "2"}, root + ".log");
  const auto st = launch.wait(60s);
  ASSERT_TRUE(st) << "did not end by itself\n" << launch.log();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30);
  EXPECT_EQ(exitCode(st), 3) << launch.log();
  EXPECT_NE(launch.log().find("problem: imu: imu: the replay ended without publishing a sample"),
            std::string::npos)
      << launch.log();
  if (!HasFailure()) fsys::remove_all(root);
}

// x-io's recording through the compass with field bounds that refuse every magnetometer sample:
// it used to write a header-only file and exit 0; now the compass and the recorder each name it.
TEST(RunEnd, ACompassThatNeverGivesAHeadingIsAProblem) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-run-end-compass-" + std::to_string(getpid());
  fsys::remove_all(root);
  Process launch(
      {kFusion, "launch", kSource + "/launch_configs/compass_xio.yaml", "--idle", "2", "--duration",
       "90", "--set", "components.compass.parameters.field_bounds_uT=[200, 300]", "--set",
       "components.recorder.parameters.output_dir=" + root},
      root + ".log");
  const auto st = launch.wait(120s);
  ASSERT_TRUE(st) << launch.log();
  const std::string log = launch.log();
  EXPECT_EQ(exitCode(st), 3) << log;
  EXPECT_NE(log.find("problem: compass: no heading over the whole run"), std::string::npos) << log;
  EXPECT_NE(log.find("heading_compass.csv is empty"), std::string::npos) << log;
  if (!HasFailure()) fsys::remove_all(root);
}
