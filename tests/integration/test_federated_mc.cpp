// Monte Carlo through the components: the default vehicle (launch_configs/demo.yaml: drivers,
// synchronizer, two local filters, master, centralized baseline, recorder; 300 s) over 20 seeds
// of its scenario, in no-reset and in fusion-reset mode, each seed run twice through
// `fusion launch` and `fusion evaluate`: with every sensor on its own clock as the scenario ships
// (IMU +0.37 ms, magnetometer +1.3 ms +- 2 ms, GNSS +3.7 ms +- 1 ms) and with the clock keys
// removed (every stream on one grid). The bounds (../shared/notes/federated-filter.md): locals
// with beta < 1 and the no-reset master are conservative by construction, so their 20-seed mean
// NEES must stay below the upper 95 % bound of a 20-run mean of chi-square(9); the fusion-reset
// master must be inside both bounds. Both hold on both clocks, and the offset clocks change no
// estimator's mean NEES by more than the Monte-Carlo error of the paired difference (3 standard
// errors over the seeds).
#include <gtest/gtest.h>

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
constexpr int kSeeds = 20;

struct Row {
  double hor = 0, nees = 0, n_pos = 0, n_vel = 0, n_att = 0;  // n_*: 3-dof blocks
};

// One seed of the default vehicle: estimator -> (horizontal RMSE, mean NEES). on_grid: the
// scenario's clock keys removed.
std::map<std::string, Row> runSeed(const std::string& root, const std::string& mode, int seed,
                                   bool on_grid) {
  std::ifstream in(kSource + "/launch_configs/scenarios/ground_drive.yaml");
  std::ostringstream sc;
  sc << in.rdbuf();
  const std::string tag = std::to_string(seed) + (on_grid ? "grid" : "clocks");
  const std::string scenario = root + "/seed" + tag + ".yaml";
  std::string text =
      std::regex_replace(sc.str(), std::regex("\nseed: [0-9]+"), "\nseed: " + std::to_string(seed));
  if (on_grid)
    text = std::regex_replace(text, std::regex("\n *clock_(offset|jitter)_s:[^\n]*"), "");
  EXPECT_EQ(on_grid, !std::regex_search(text, std::regex("\n *clock_offset_s:")));
  std::ofstream(scenario) << text;
  const std::string out = root + "/" + mode + tag;
  std::vector<std::string> sets = {"components.master.parameters.mode=" + mode};
  for (const char* s : {"imu", "mag", "gnss"})
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + scenario);
  fusion::test::launchToEnd(kSource + "/launch_configs/demo.yaml", out, sets);
  std::map<std::string, Row> t;
  for (const auto& [name, e] : fusion::test::evaluateScores(out + "/demo", 10))
    t[name] = Row{e.hor, e.nees, e.n_pos, e.n_vel, e.n_att};
  EXPECT_EQ(t.size(), 5u) << out;
  fsys::remove_all(out);
  return t;
}

struct MonteCarlo {
  std::map<std::string, Row> grid, clocks;  // means over the seeds
  std::map<std::string, double> diff_se;    // standard error of the paired NEES difference
};

// The means over the seeds, per estimator, on one grid and on the offset clocks.
MonteCarlo monteCarlo(const std::string& mode) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-mc-" + mode + "-" + std::to_string(getpid());
  fsys::remove_all(root);
  fsys::create_directories(root);
  MonteCarlo mc;
  std::map<std::string, std::vector<double>> diffs;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto g = runSeed(root, mode, seed, true);
    const auto c = runSeed(root, mode, seed, false);
    std::printf("[%s] seed %2d:", mode.c_str(), seed);
    for (const auto& [name, r] : c) {
      mc.clocks[name].hor += r.hor / kSeeds;
      mc.clocks[name].nees += r.nees / kSeeds;
      mc.clocks[name].n_pos += r.n_pos / kSeeds;
      mc.clocks[name].n_vel += r.n_vel / kSeeds;
      mc.clocks[name].n_att += r.n_att / kSeeds;
      if (g.count(name)) {
        mc.grid[name].hor += g.at(name).hor / kSeeds;
        mc.grid[name].nees += g.at(name).nees / kSeeds;
        mc.grid[name].n_pos += g.at(name).n_pos / kSeeds;
        mc.grid[name].n_vel += g.at(name).n_vel / kSeeds;
        mc.grid[name].n_att += g.at(name).n_att / kSeeds;
        diffs[name].push_back(r.nees - g.at(name).nees);
      }
      std::printf("  %s %.3f m NEES %.2f (grid %.2f)", name.c_str(), r.hor, r.nees,
                  g.count(name) ? g.at(name).nees : NAN);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  for (const auto& [name, d] : diffs) {
    double m = 0, v = 0;
    for (double x : d)
      m += x / static_cast<double>(d.size());
    for (double x : d)
      v += (x - m) * (x - m) / static_cast<double>(d.size() - 1);
    mc.diff_se[name] = std::sqrt(v / static_cast<double>(d.size()));
  }
  fsys::remove_all(root);
  return mc;
}

void report(const std::string& mode, const MonteCarlo& mc) {
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  for (const auto& [name, r] : mc.clocks)
    std::printf(
        "%s, %d seeds: %-12s mean NEES offset clocks %.2f, one grid %.2f (paired SE %.2f; "
        "bounds %.2f..%.2f), hor. RMSE %.3f m / %.3f m; per 3-dof block (offset clocks) "
        "pos %.2f vel %.2f att %.2f\n",
        mode.c_str(), kSeeds, name.c_str(), r.nees, mc.grid.at(name).nees, mc.diff_se.at(name),
        b.lower, b.upper, r.hor, mc.grid.at(name).hor, r.n_pos, r.n_vel, r.n_att);
  std::fflush(stdout);
}

// Offset clocks change no mean NEES beyond the Monte-Carlo error of the paired difference.
void expectClocksChangeNothing(const MonteCarlo& mc) {
  for (const auto& [name, r] : mc.clocks) {
    const double d = r.nees - mc.grid.at(name).nees;
    EXPECT_LE(std::abs(d), 3 * mc.diff_se.at(name) + 0.05)
        << name << ": offset clocks moved the mean NEES by " << d;
  }
}

}  // namespace

TEST(FederatedMonteCarlo, NoResetLocalsAndMasterAreConservativeOver20SeedsOnAnyClock) {
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  const auto mc = monteCarlo("no_reset");
  report("no_reset", mc);
  for (const auto* m : {&mc.clocks, &mc.grid}) {
    ASSERT_EQ(m->size(), 5u);
    for (const char* n : {"local_gnss", "local_mag", "master", "now"})
      EXPECT_LT(m->at(n).nees, b.upper) << n << " overconfident";
    // RMSE: the master no worse than the best local, within 1.5x of the centralized baseline.
    EXPECT_LE(m->at("master").hor,
              std::min(m->at("local_gnss").hor, m->at("local_mag").hor) * 1.02);
    EXPECT_LE(m->at("master").hor, 1.5 * m->at("centralized").hor);
  }
  expectClocksChangeNothing(mc);
  // The centralized baseline (beta = 1, every sensor) is inside both bounds: since the
  // magnetometer heading's tilt leak is in its Jacobian (it was added to R as white noise, and
  // the mean was 11.3 > 10.95, all of it heading).
  for (const auto* m : {&mc.clocks, &mc.grid}) {
    EXPECT_GT(m->at("centralized").nees, b.lower) << "centralized conservative";
    EXPECT_LT(m->at("centralized").nees, b.upper) << "centralized overconfident";
  }
}

TEST(FederatedMonteCarlo, FusionResetMasterIsConsistentOver20SeedsOnAnyClock) {
  const auto b = fusion::estimation::averageChiSquareBounds(9, kSeeds, 0.95);
  const auto mc = monteCarlo("fusion_reset");
  report("fusion_reset", mc);
  for (const auto* m : {&mc.clocks, &mc.grid}) {
    ASSERT_EQ(m->size(), 5u);
    EXPECT_GT(m->at("master").nees, b.lower) << "master conservative";
    EXPECT_LT(m->at("master").nees, b.upper) << "master overconfident";
    // nav_now carries the master's covariance forward with the IMU noise: as consistent.
    EXPECT_GT(m->at("now").nees, b.lower) << "nav_now conservative";
    EXPECT_LT(m->at("now").nees, b.upper) << "nav_now overconfident";
    for (const char* n : {"local_gnss", "local_mag"})
      EXPECT_LT(m->at(n).nees, b.upper) << n << " overconfident";
    EXPECT_LE(m->at("master").hor, 1.5 * m->at("centralized").hor);
  }
  expectClocksChangeNothing(mc);
}
