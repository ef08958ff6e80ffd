// Monte Carlo of the air vehicle (launch_configs/multicopter.yaml: IMU 400 Hz, magnetometer
// 100 Hz, GNSS 5 Hz, every stream on its own clock; no non-holonomic constraint) over 6 seeds of
// scenarios/multicopter.yaml, through `fusion launch` and `fusion evaluate`, in no-reset mode
// (about 2.5 min). Asserted: the magnetometer local, whose position and velocity are
// unobservable without NHC, is honest (its covariance grows with its drift: mean NEES below the
// upper 95 % bound of a 6-run mean of chi-square(9), position block below 3) instead of claiming
// metres while it is kilometres off; the master keeps the GNSS local's accuracy; the GNSS-aided
// filters (centralized, local_gnss, master) are consistent, inside the two-sided bound. Measured
// 2026-12-19: mean NEES centralized 8.61, local_gnss 7.70, master 9.20 (bounds 5.93..12.70),
// blocks 2.3-3.4; they were 13.4 / 10.6 / 14.4 while the filters ran the default IMU noise
// instead of the scenario's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "evaluate_table.hpp"
#include "fusion/estimation/consistency.hpp"
#include "launch_to_end.hpp"
#include "process.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {

const std::string kFusion = FUSION_CLI;
const std::string kSource = FUSION_SOURCE_DIR;
constexpr int kSeeds = 6;

struct Row {
  double hor = 0, nees = 0, n_pos = 0, n_vel = 0, n_att = 0;
};

std::map<std::string, Row> runSeed(const std::string& root, int seed) {
  std::ifstream in(kSource + "/launch_configs/scenarios/multicopter.yaml");
  std::ostringstream sc;
  sc << in.rdbuf();
  EXPECT_TRUE(std::regex_search(sc.str(), std::regex("\n *clock_offset_s:")));
  const std::string scenario = root + "/seed" + std::to_string(seed) + ".yaml";
  std::ofstream(scenario) << std::regex_replace(sc.str(), std::regex("\nseed: [0-9]+"),
                                                "\nseed: " + std::to_string(seed));
  const std::string out = root + "/run" + std::to_string(seed);
  std::vector<std::string> sets;
  for (const char* s : {"imu", "mag", "gnss"})
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + scenario);
  fusion::test::launchToEnd(kSource + "/launch_configs/multicopter.yaml", out, sets);
  std::map<std::string, Row> t;
  for (const auto& [name, e] : fusion::test::evaluateScores(out + "/multicopter", 10))
    t[name] = Row{e.hor, e.nees, e.n_pos, e.n_vel, e.n_att};
  EXPECT_EQ(t.size(), 5u) << out;
  fsys::remove_all(out);
  return t;
}

}  // namespace

TEST(MulticopterMonteCarlo, TheMagnetometerLocalIsHonestWithoutNhcAndTheMasterKeepsGnssAccuracy) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-copter-mc-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  std::map<std::string, Row> mean;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto r = runSeed(root, seed);
    std::printf("[multicopter] seed %2d:", seed);
    for (const auto& [name, x] : r) {
      mean[name].hor += x.hor / kSeeds;
      mean[name].nees += x.nees / kSeeds;
      mean[name].n_pos += x.n_pos / kSeeds;
      mean[name].n_vel += x.n_vel / kSeeds;
      mean[name].n_att += x.n_att / kSeeds;
      std::printf("  %s %.3f m NEES %.2f", name.c_str(), x.hor, x.nees);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  fsys::remove_all(root);
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  for (const auto& [name, x] : mean)
    std::printf(
        "multicopter, %d seeds: %-12s mean NEES %.2f (bounds %.2f..%.2f; per 3-dof block pos "
        "%.2f vel %.2f att %.2f), hor. RMSE %.3f m\n",
        kSeeds, name.c_str(), x.nees, b.lower, b.upper, x.n_pos, x.n_vel, x.n_att, x.hor);
  ASSERT_EQ(mean.size(), 5u);
  EXPECT_LT(mean.at("local_mag").nees, b.upper) << "local_mag overconfident";
  // The magnetometer local drifts (no position or velocity aiding) but knows it.
  EXPECT_GT(mean.at("local_mag").hor, 10.0);
  EXPECT_LT(mean.at("local_mag").n_pos, 3.0);
  EXPECT_LE(mean.at("master").hor, 1.05 * mean.at("local_gnss").hor);
  // The GNSS-aided filters consistent: inside the two-sided bound of a 6-run mean, and no 3-dof
  // block above 4 (3 is consistent). Before the filters were given the scenario's IMU noise they
  // ran the defaults and were overconfident (10 seeds: centralized 13.4, master 14.4).
  for (const char* name : {"centralized", "local_gnss", "master"}) {
    const Row& x = mean.at(name);
    EXPECT_GT(x.nees, b.lower) << name << " too conservative";
    EXPECT_LT(x.nees, b.upper) << name << " overconfident";
    EXPECT_LT(std::max({x.n_pos, x.n_vel, x.n_att}), 4.0) << name << ": a block overconfident";
  }
}
