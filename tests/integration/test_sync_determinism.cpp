// The synchronizer's output does not depend on DDS delivery timing: simulated sensors ->
// synchronizer -> recorder give byte-identical run folders in one process, split over two
// processes, and at 10x real time instead of as fast as possible.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kDir = FUSION_TEST_LAUNCH_DIR;

long lines(const std::string& s) {
  return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

// Runs a launch file with the recorder writing to <root>/<name>; returns the run folder.
fsys::path run(const std::string& file, const std::string& root, const std::string& name,
               const std::string& duration, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {kFusion,
                                   "launch",
                                   kDir + "/" + file,
                                   "--duration",
                                   duration,
                                   "--set",
                                   "components.recorder.parameters.output_dir=" + root,
                                   "--set",
                                   "components.recorder.parameters.run_name=" + name};
  args.insert(args.end(), extra.begin(), extra.end());
  Process p(args, root + "/" + name + ".log");
  const auto status = p.wait(60s);
  EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << p.log();
  return fsys::path(root) / name;
}

}  // namespace

TEST(SyncDeterminism, SameLogSameBytesInOneProcessAcrossProcessesAndAtAnySpeed) {
  fusion::test::testDomain();  // exported as FUSION_DOMAIN_ID to the launched processes
  const std::string root = "/tmp/fusion-determinism-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  const fsys::path one = run("sim_sync_record.yaml", root, "one_process", "7");
  const fsys::path two = run("sim_sync_record_split.yaml", root, "two_processes", "8");
  std::vector<std::string> slow;
  for (const char* c : {"imu", "mag", "gnss"})
    slow.insert(slow.end(), {"--set", std::string("components.") + c + ".parameters.speed=10"});
  const fsys::path paced = run("sim_sync_record.yaml", root, "ten_x", "12", slow);

  // The scenario: 60 s, IMU 100 Hz, mag 50 Hz aligned to the IMU, GNSS 10 Hz minus a 5 s outage.
  const std::string order = fusion::test::readFile(one / "sync_order.csv");
  EXPECT_EQ(lines(fusion::test::readFile(one / "sync_imu.csv")), 1 + 6001);
  EXPECT_EQ(lines(fusion::test::readFile(one / "sync_mag.csv")),
            1 + 6000);  // the first IMU sample has no "before"
  EXPECT_EQ(lines(fusion::test::readFile(one / "sync_gnss.csv")), 1 + 601 - 50);
  EXPECT_EQ(lines(order), 1 + 6001 + 6000 + 551);
  EXPECT_TRUE(fsys::exists(one / "launch.yaml"));
  EXPECT_TRUE(fsys::exists(one / "scenario_gnss.yaml"));
  // truth.csv at the IMU's 100 Hz sample times, starting at rest at the scenario's start point
  const std::string truth = fusion::test::readFile(one / "truth.csv");
  EXPECT_EQ(lines(truth), 1 + 6001);
  EXPECT_EQ(truth.substr(0, truth.find('\n')),
            "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps,qw,qx,qy,qz,roll_rad,"
            "pitch_rad,yaw_rad,gyro_bias_x_radps,gyro_bias_y_radps,gyro_bias_z_radps,"
            "accel_bias_x_mps2,accel_bias_y_mps2,accel_bias_z_mps2");
  EXPECT_EQ(truth.find("\n0,47.39"), truth.find('\n'));  // t = 0 at the start latitude
  // faults.csv: the scenario's outage (30 s + 5 s) and jump (45 s + 0.5 s), in time order
  EXPECT_EQ(fusion::test::readFile(one / "faults.csv"),
            "t_ns,end_ns,sensor,kind,detail\n30000000000,35000000000,gnss,outage,\n"
            "45000000000,45500000000,gnss,jump,offset_ned_m=20.000000 0.000000 0.000000\n");
  EXPECT_NE(fusion::test::readFile(one / "launch.yaml").find("synchronizer"), std::string::npos);
  for (const char* f : {"sync_order.csv", "sync_imu.csv", "sync_mag.csv", "sync_gnss.csv"}) {
    EXPECT_TRUE(fusion::test::readFile(one / f) == fusion::test::readFile(two / f))
        << f << " differs between one and two processes";
    EXPECT_TRUE(fusion::test::readFile(one / f) == fusion::test::readFile(paced / f))
        << f << " differs between fast and 10x replay";
  }
  fsys::remove_all(root);
}
