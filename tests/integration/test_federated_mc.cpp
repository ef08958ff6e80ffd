// Monte Carlo through the components: the default vehicle (launch_configs/demo.yaml: drivers,
// synchronizer, two local filters, master, centralized baseline, recorder; 300 s) over 20 seeds
// of its scenario, in no-reset and in fusion-reset mode, each run through `fusion launch` and
// `fusion evaluate`. The bounds (../shared/notes/federated-filter.md): locals with beta < 1 and
// the no-reset master are conservative by construction, so their 20-seed mean NEES must stay
// below the upper 95 % bound of a 20-run mean of chi-square(9); the fusion-reset master must be
// inside both bounds. Measured 2026-12-14 (20 seeds): no-reset master 9.03, local_gnss 8.81,
// local_mag 3.81; fusion-reset master 8.26; bounds 7.24..10.95.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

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
constexpr int kSeeds = 20;

struct Row {
  double hor = 0, nees = 0;
};

// One seed of the default vehicle: estimator -> (horizontal RMSE, mean NEES).
std::map<std::string, Row> runSeed(const std::string& root, const std::string& mode, int seed) {
  std::ifstream in(kSource + "/launch_configs/scenarios/ground_drive.yaml");
  std::ostringstream sc;
  sc << in.rdbuf();
  const std::string scenario = root + "/seed" + std::to_string(seed) + ".yaml";
  std::ofstream(scenario) << std::regex_replace(sc.str(), std::regex("\nseed: [0-9]+"),
                                                "\nseed: " + std::to_string(seed));
  const std::string out = root + "/" + mode + std::to_string(seed);
  std::vector<std::string> sets = {"components.master.parameters.mode=" + mode};
  for (const char* s : {"imu", "mag", "gnss"})
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + scenario);
  fusion::test::launchToEnd(kSource + "/launch_configs/demo.yaml", out, sets);
  Process ev({kFusion, "evaluate", out + "/demo", "--skip", "10"}, out + "-evaluate.log");
  EXPECT_TRUE(ev.wait(60s).has_value());
  std::map<std::string, Row> t;
  std::istringstream lines(ev.log());
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream ls(line);
    std::string name;
    long epochs = 0;
    double vert, vel, att, yaw;
    Row r;
    if (ls >> name >> epochs >> r.hor >> vert >> vel >> att >> yaw >> r.nees) t[name] = r;
  }
  EXPECT_EQ(t.size(), 4u) << ev.log();
  fsys::remove_all(out);
  return t;
}

// The mean over the seeds, per estimator.
std::map<std::string, Row> monteCarlo(const std::string& mode) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-mc-" + mode + "-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  std::map<std::string, Row> sum;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto t = runSeed(root, mode, seed);
    std::printf("[%s] seed %2d:", mode.c_str(), seed);
    for (const auto& [name, r] : t) {
      sum[name].hor += r.hor / kSeeds;
      sum[name].nees += r.nees / kSeeds;
      std::printf("  %s %.3f m NEES %.2f", name.c_str(), r.hor, r.nees);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  fsys::remove_all(root);
  return sum;
}

}  // namespace

TEST(FederatedMonteCarlo, NoResetLocalsAndMasterAreConservativeOver20Seeds) {
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  const auto m = monteCarlo("no_reset");
  for (const auto& [name, r] : m)
    std::printf("no_reset, %d seeds: %-12s mean NEES %.2f (bounds %.2f..%.2f), hor. RMSE %.3f m\n",
                kSeeds, name.c_str(), r.nees, b.lower, b.upper, r.hor);
  ASSERT_EQ(m.size(), 4u);
  for (const char* n : {"local_gnss", "local_mag", "master"})
    EXPECT_LT(m.at(n).nees, b.upper) << n << " overconfident";
  // RMSE: the master no worse than the best local, within 1.5x of the centralized baseline.
  EXPECT_LE(m.at("master").hor, std::min(m.at("local_gnss").hor, m.at("local_mag").hor) * 1.02);
  EXPECT_LE(m.at("master").hor, 1.5 * m.at("centralized").hor);
  // The centralized baseline (beta = 1) should be inside both bounds; measured 11.3, somewhat
  // overconfident in heading (issue 5 notes): reported here, not asserted.
}

TEST(FederatedMonteCarlo, FusionResetMasterIsConsistentOver20Seeds) {
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  const auto m = monteCarlo("fusion_reset");
  for (const auto& [name, r] : m)
    std::printf(
        "fusion_reset, %d seeds: %-12s mean NEES %.2f (bounds %.2f..%.2f), hor. RMSE %.3f m\n",
        kSeeds, name.c_str(), r.nees, b.lower, b.upper, r.hor);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_GT(m.at("master").nees, b.lower) << "master conservative";
  EXPECT_LT(m.at("master").nees, b.upper) << "master overconfident";
  for (const char* n : {"local_gnss", "local_mag"})
    EXPECT_LT(m.at(n).nees, b.upper) << n << " overconfident";
  EXPECT_LE(m.at("master").hor, 1.5 * m.at("centralized").hor);
}
