// The federated vehicle end to end, through `fusion launch` and `fusion evaluate`:
// - the default vehicle (launch_configs/demo.yaml): the master is no worse than the best local
//   and close to the centralized baseline, every estimator's NEES is plausible;
// - split over processes, one local filter's process killed mid-run while the vehicle moves: the
//   master keeps publishing without a gap; the respawned local rejoins from the master's fused
//   state (it cannot align at rest), is re-admitted, and both stay consistent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "evaluate_table.hpp"
#include "launch_to_end.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kSource = FUSION_SOURCE_DIR;

using Row = fusion::test::EvaluateRow;

// The scores of `fusion evaluate`, by estimator.
std::map<std::string, Row> evaluate(const std::string& run, double skip) {
  return fusion::test::evaluateScores(run, skip);
}

std::vector<int64_t> stamps(const fsys::path& csv) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  std::vector<int64_t> t;
  while (std::getline(f, line))
    t.push_back(std::stoll(line.substr(0, line.find(','))));
  return t;
}

}  // namespace

TEST(Federated, DefaultVehicleMasterIsNoWorseThanTheBestLocalAndCloseToCentralized) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-federated-" + std::to_string(getpid());
  fsys::remove_all(root);
  fusion::test::launchToEnd(kSource + "/launch_configs/demo.yaml", root);
  if (HasFailure()) return;
  const auto t = evaluate(root + "/demo", 10);
  ASSERT_EQ(t.size(), 5u) << "estimators in the table";
  const Row& m = t.at("master");
  const Row& g = t.at("local_gnss");
  const Row& c = t.at("centralized");
  std::printf("horizontal RMSE: master %.3f, local_gnss %.3f, local_mag %.3f, centralized %.3f m\n",
              m.hor, g.hor, t.at("local_mag").hor, c.hor);
  EXPECT_LE(m.hor, std::min(g.hor, t.at("local_mag").hor) * 1.02);  // no worse than the best local
  EXPECT_LE(m.hor, 1.5 * c.hor);                                    // stated factor: 1.5
  EXPECT_LE(m.yaw, std::min(g.yaw, t.at("local_mag").yaw) * 1.02);
  // nav_now: the master's estimate carried to every IMU sample (100 Hz, recorded at 10 Hz): scored
  // at 10x the epochs, as accurate as the master to what 1 s of dead reckoning adds. Measured
  // 2026-12-16: 0.206 m against the master's 0.186 m, NEES 7.68 against 7.56.
  const Row& now = t.at("now");
  std::printf("nav_now: %ld epochs, %.3f m, NEES %.2f (master %ld epochs)\n", now.epochs, now.hor,
              now.nees, m.epochs);
  EXPECT_GT(now.epochs, 9 * m.epochs);  // recorded at 10 Hz (record_period_s), the master at 1 Hz
  EXPECT_LE(now.hor, 1.25 * m.hor);
  EXPECT_LE(now.yaw, 1.25 * m.yaw);
  for (const auto& [name, r] :
       t) {  // consistent (9) or conservative (beta < 1), never overconfident
    EXPECT_GT(r.nees, 1.0) << name;
    EXPECT_LT(r.nees, 12.0) << name;
  }
  fsys::remove_all(root);
}

TEST(Federated, FusionResetModeFeedsTheMasterBackAndStaysConsistent) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-federated-reset-" + std::to_string(getpid());
  fsys::remove_all(root);
  fusion::test::launchToEnd(kSource + "/launch_configs/demo.yaml", root,
                            {"components.master.parameters.mode=fusion_reset"});
  if (HasFailure()) return;
  const auto t = evaluate(root + "/demo", 10);
  ASSERT_EQ(t.size(), 5u);
  std::printf(
      "fusion reset, horizontal RMSE: master %.3f, local_gnss %.3f, local_mag %.3f, "
      "centralized %.3f m\n",
      t.at("master").hor, t.at("local_gnss").hor, t.at("local_mag").hor, t.at("centralized").hor);
  // The magnetometer local now shares the GNSS information through the resets.
  EXPECT_LT(t.at("local_mag").hor, 1.0);
  EXPECT_LE(t.at("master").hor, 1.5 * t.at("centralized").hor);
  for (const auto& [name, r] : t) {
    EXPECT_GT(r.nees, 1.0) << name;
    EXPECT_LT(r.nees, 12.0) << name;
  }
  fsys::remove_all(root);
}

TEST(Federated, ALocalKilledWhileMovingRejoinsFromTheMasterAndIsReadmitted) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-federated-kill-" + std::to_string(getpid());
  fsys::remove_all(root);
  Process launch({kFusion, "launch", kSource + "/tests/launch/federated_nodes.yaml", "--duration",
                  "36", "--set", "components.recorder.parameters.output_dir=" + root},
                 root + ".log");
  // 60 s of data at 2x: kill the GNSS-aided local about 20 s of data in.
  const auto pid = launch.waitForLog("started node gnss_filter \\(pid ([0-9]+)\\)", 10s);
  ASSERT_TRUE(pid) << launch.log();
  ASSERT_TRUE(launch.waitForLog("aligned at t = 8", 20s)) << launch.log();
  std::this_thread::sleep_for(6s);
  ASSERT_EQ(kill(std::stoi(*pid), SIGKILL), 0);
  const auto st = launch.wait(60s);
  ASSERT_TRUE(st.has_value()) << launch.log();
  const auto t = stamps(root + "/fed/nav_master.csv");
  ASSERT_GT(t.size(), 40u) << launch.log();
  EXPECT_GE(t.back(), 55'000'000'000) << "the master published to the end of the data";
  for (std::size_t i = 1; i < t.size(); ++i)
    EXPECT_LE(t[i] - t[i - 1], 2'000'000'000) << "gap longer than two master periods at " << t[i];
  // The respawned local (its node `respawn: true`) could not align at rest while the vehicle
  // moved: it started from the master's fused state at a grid time after the kill...
  const auto start = launch.waitForLog(
      "started from the master's fused state at t = ([0-9]+)\\.[0-9]+ s \\(rejoining", 0s);
  ASSERT_TRUE(start) << launch.log();
  const int64_t t_start = std::stoll(*start) * 1'000'000'000;
  EXPECT_GT(t_start, 15'000'000'000);
  EXPECT_EQ(launch.log().find("never aligned"), std::string::npos) << launch.log();
  // ... published from there to the end of the data, every grid time ...
  const auto tl = stamps(root + "/fed/nav_local_gnss.csv");
  ASSERT_FALSE(tl.empty());
  EXPECT_GE(tl.back(), 59'000'000'000);
  long after = 0;
  for (int64_t s : tl)
    after += s > t_start + 3'000'000'000;
  EXPECT_GE(after, (59'000'000'000 - t_start - 3'000'000'000) / 100'000'000 - 1);
  // ... and the master re-admitted it: at the end it fuses every local again (status 0).
  EXPECT_TRUE(launch.waitForLog("re-admitted local_gnss at t = ", 0s)) << launch.log();
  std::ifstream h(root + "/fed/health_master.csv");
  std::string line, last;
  while (std::getline(h, line))
    last = line;
  EXPECT_EQ(last.substr(last.find(',') + 1, 1), "0") << "status ok: " << last;
  // Consistent: the rejoined local (beta 0.5: conservative, below the 9-dof mean) and the master.
  const auto e = evaluate(root + "/fed", 0);
  ASSERT_TRUE(e.count("master") && e.count("local_gnss"));
  EXPECT_LT(e.at("master").hor, 3.0);
  EXPECT_GT(e.at("master").nees, 0.5);
  EXPECT_LT(e.at("master").nees, 12.0);
  EXPECT_LT(e.at("local_gnss").hor, 3.0);
  EXPECT_LT(e.at("local_gnss").nees, 9.0);
  fsys::remove_all(root);
}

// RTS smoothing of the recorded forward pass (fusion smooth) against the real-time filter on the
// default vehicle. Measured 2026-12-14: local_gnss 0.192 -> 0.064 m horizontal RMSE (3.0x), in
// the 15 s GNSS outage 0.648 -> 0.113 m (5.7x); smoothed mean NEES 7.2.
TEST(Federated, TheSmootherBeatsTheFilterMostOfAllThroughTheGnssOutage) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-smooth-" + std::to_string(getpid());
  fsys::remove_all(root);
  fusion::test::launchToEnd(
      kSource + "/launch_configs/demo.yaml", root,
      {"components.local_gnss.parameters.smoother_file=" + root + "/demo/smoother_local_gnss.bin"});
  if (HasFailure()) return;
  Process sm({kFusion, "smooth", root + "/demo"}, root + "-smooth.log");
  const auto st = sm.wait(120s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << sm.log();
  Process ev({kFusion, "evaluate", root + "/demo", "--skip", "10"}, root + "-evaluate.log");
  ASSERT_TRUE(ev.wait(60s).has_value());
  const std::string out = ev.log();
  std::printf("%s", out.c_str());
  const auto t = evaluate(root + "/demo", 10);
  ASSERT_TRUE(t.count("local_gnss_smoothed")) << out;
  const Row& f = t.at("local_gnss");
  const Row& s = t.at("local_gnss_smoothed");
  EXPECT_LT(s.hor, 0.6 * f.hor);
  EXPECT_LT(s.vel, f.vel);
  EXPECT_LT(s.yaw, f.yaw);
  EXPECT_GT(s.nees, 2.0);
  EXPECT_LT(s.nees, 12.0) << "the smoothed covariance must tell the truth too";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(R"(GNSS outage [0-9.-]+ s.* local_gnss ([0-9.]+) local_gnss_smoothed ([0-9.]+))")))
      << out;
  const double ratio = std::stod(m[1]) / std::stod(m[2]);
  std::printf("GNSS outage: filter / smoother horizontal RMSE = %.1f\n", ratio);
  EXPECT_GT(ratio, 3.0) << "the smoother's gain is largest in the outage";
  EXPECT_GT(ratio, f.hor / s.hor);
  fsys::remove_all(root);
}

// A magnetometer that steps (a new 12 uT hard iron for 20 s), then goes silent for 10 s, and an
// IMU that goes silent for 0.5 s (tests/launch/scenarios/faulty_drive.yaml): each is caught by a
// stated check and reported, and no estimate is corrupted. Measured 2026-12-14: master 0.13 m
// horizontal, NEES 6.6; local_mag 1.6 m (dead reckoning through both), NEES 0.4.
TEST(Federated, AMagnetometerStepASilentMagnetometerAndAnImuGapCorruptNoEstimate) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-faults-" + std::to_string(getpid());
  fsys::remove_all(root);
  const std::string log = fusion::test::launchToEnd(kSource + "/tests/launch/faults.yaml", root);
  if (HasFailure()) return;
  auto has = [&](const std::string& re) { return std::regex_search(log, std::regex(re)); };
  // The step: off the learnt field (magnitude / inclination) or gated out, never followed.
  EXPECT_TRUE(has(R"(local_mag\] mag silent: no usable sample since t = 19\.98)")) << log;
  EXPECT_TRUE(has(R"(local_mag\] mag back at t = 40\.0)")) << log;
  EXPECT_FALSE(has("mag: [0-9]+ rejections in a row")) << "followed the stepped magnetometer";
  // Silent magnetometer, IMU gap.
  EXPECT_TRUE(has(R"(local_mag\] mag silent: no usable sample since t = 43\.98)")) << log;
  EXPECT_TRUE(has(R"(local_mag\] mag back at t = 54\.0)")) << log;
  EXPECT_TRUE(has(R"(local_gnss\] IMU gap of 0\.51 s before t = 40\.5)")) << log;
  EXPECT_TRUE(has(R"(local_mag\] IMU gap of 0\.51 s before t = 40\.5)")) << log;
  // One process, every driver at its end: the run ends with its data, not 2 s of silence later.
  EXPECT_TRUE(has(
      R"(the data is through \(its sources and inputs ended, [0-9]+ samples worked off\): finished)"))
      << "--idle";
  const auto t = evaluate(root + "/faults", 10);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_LT(t.at("master").hor, 0.5);
  EXPECT_LT(t.at("master").yaw, 0.5);
  EXPECT_LT(t.at("local_gnss").hor, 0.5);
  EXPECT_LT(t.at("local_mag").hor, 5.0);
  EXPECT_LT(t.at("local_mag").yaw, 1.0);
  for (const auto& [name, r] : t)
    EXPECT_LT(r.nees, 12.0) << name << ": overconfident after a fault";
  EXPECT_GT(t.at("master").nees, 1.0);
  const auto s = stamps(root + "/faults/nav_master.csv");
  for (std::size_t i = 1; i < s.size(); ++i)
    EXPECT_LE(s[i] - s[i - 1], 2'000'000'000) << "master gap at " << s[i];
  fsys::remove_all(root);
}

// INS/GNSS on the real rtklibexplorer drive with eleven injected 14.75 s GNSS outages (first fix
// + 40 s + 45 k s; the car starts moving at 38 s, with its engine idling before), against the
// untouched RTK fixes, at the antenna, the estimate interpolated at each fix's time (after the
// update's jump at a fused fix). Every outage must be covered: the filter aligns on the GNSS
// course under engine vibration before the first one. The drive's targets are asserted: with
// GNSS <= 0.08 m, mean drift at the last withheld fix <= 2.0 m. Measured 2026-12-19: 0.011 m and
// 1.96 m (before the time alignment of `fusion timing`: 0.271 m and 3.27 m); no reset rule, for
// position or velocity (with the IMU noise below the engine's vibration the velocity was twice
// rejected 10 times in a row). The launch file's
// timing is measured again here on the recorded imu and gnss topics, so that a change in a
// driver's stamps shows up as a timing change rather than only as a worse score.
TEST(Federated, RtklibexplorerDriveFollowsRtkAndDriftsLittleInElevenGnssOutages) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-drive-" + std::to_string(getpid());
  fsys::remove_all(root);
  Process launch(
      {kFusion, "launch", kSource + "/launch_configs/replay_rtklibexplorer_ins.yaml", "--duration",
       "12", "--idle", "2", "--set", "components.recorder.parameters.output_dir=" + root, "--set",
       "components.recorder.parameters.record=ins/nav,gnss,gnss_ref,imu"},
      root + ".log");
  const auto st = launch.wait(60s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << launch.log();
  Process ev({kFusion, "evaluate", root + "/drive_ins", "--reference", "gnss_ref.csv"},
             root + "-evaluate.log");
  ASSERT_TRUE(ev.wait(60s).has_value());
  const std::string out = ev.log();
  std::printf("%s", out.c_str());
  const std::regex rmse("RMSE ([0-9.]+) m"), drift("gap: ([0-9.na]+) m"),
      summary("gaps covered ([0-9]+) of ([0-9]+), drift mean ([0-9.]+) m, worst ([0-9.]+) m");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, rmse)) << out;
  EXPECT_LE(std::stod(m[1]), 0.08) << "following the RTK fixes (target: <= 0.08 m)";
  int gaps = 0;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), drift); it != std::sregex_iterator();
       ++it, ++gaps)
    EXPECT_LT(std::stod((*it)[1]), 10.0) << out;
  EXPECT_EQ(gaps, 11) << out;
  ASSERT_TRUE(std::regex_search(out, m, summary)) << out;
  EXPECT_EQ(m[1], "11") << "every outage covered: aligned before the first\n" << out;
  EXPECT_LE(std::stod(m[3]), 2.0) << "mean outage-end drift (target: <= 2.0 m)\n" << out;
  const std::string log = launch.log();
  EXPECT_NE(log.find("aligned at t = 1752003298"), std::string::npos)
      << "on the GNSS course 39.75 s after the first fix\n"
      << log;
  EXPECT_EQ(log.find("rejections in a row"), std::string::npos)
      << "neither a re-acquisition after an outage nor the fixes between need the reset rule\n"
      << log;

  // The timing the launch file compensates, measured again: the IMU now on the positions' time
  // (within 10 ms), the receiver's velocity still 0.128 s behind its positions (a property of the
  // receiver, compensated in the filter, not in the recorded fixes).
  Process timing({kFusion, "timing", root + "/drive_ins"}, root + "-timing.log");
  const auto ts = timing.wait(60s);
  ASSERT_TRUE(ts && WIFEXITED(*ts) && WEXITSTATUS(*ts) == 0) << timing.log();
  const std::string t = timing.log();
  std::printf("%s", t.c_str());
  const std::regex lag("velocity lags its positions by (-?[0-9.]+) s"),
      imu("IMU stamps are ([0-9.]+) s ");
  ASSERT_TRUE(std::regex_search(t, m, lag)) << t;
  EXPECT_NEAR(std::stod(m[1]), 0.128, 0.01) << t;
  ASSERT_TRUE(std::regex_search(t, m, imu)) << t;
  EXPECT_LT(std::stod(m[1]), 0.01) << t;
  fsys::remove_all(root);
}

// The same log gives the same estimates in one process and over four processes: the
// federated vehicle of federated_nodes.yaml (2x real time), once in one node, once split.
TEST(Federated, SameEstimatesInOneProcessAndAcrossFourProcesses) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-federated-same-" + std::to_string(getpid());
  fsys::remove_all(root);
  for (const char* file : {"federated_one.yaml", "federated_nodes.yaml"}) {
    // A generous wait so that a loaded machine (ctest -j) never makes a stalled process look
    // silent: the synchronizer waits 4 s of arrival time (the master's bound for a live but
    // silent local is 30 s by default).
    Process launch({kFusion, "launch", kSource + "/tests/launch/" + file, "--duration", "34",
                    "--set", "components.recorder.parameters.output_dir=" + root + "/" + file,
                    "--set", "components.sync.parameters.max_wait_ms=4000"},
                   root + "-" + file + ".log");
    const auto st = launch.wait(60s);
    ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << launch.log();
  }
  for (const char* f : {"nav_master.csv", "nav_local_gnss.csv"}) {
    const std::string one = fusion::test::readFile(root + "/federated_one.yaml/fed/" + f);
    const std::string four = fusion::test::readFile(root + "/federated_nodes.yaml/fed/" + f);
    EXPECT_GT(std::count(one.begin(), one.end(), '\n'), 40) << f;
    EXPECT_TRUE(one == four) << f << " differs between one process and four";
  }
  fsys::remove_all(root);
}
