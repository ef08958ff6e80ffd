// Raw GNSS through the components: a simulated receiver under a simulated constellation (the gnss
// driver publishes GnssRaw and fixes solved from it), the synchronizer merging the raw epochs,
// and two ins_filters on the same data, one tightly coupled (aiding gnss_raw), one loosely
// (aiding gnss). With three satellites for 60 s the loosely coupled one has no fix; the test
// scores both against truth.csv in that window.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "evaluate_table.hpp"
#include "launch_to_end.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

namespace fsys = std::filesystem;

namespace {

const std::string kLaunch = FUSION_TEST_LAUNCH_DIR;

std::vector<std::vector<double>> rows(const fsys::path& p) {
  std::vector<std::vector<double>> out;
  std::istringstream in(fusion::test::readFile(p));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::istringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');)
      r.push_back(std::stod(f));
    out.push_back(r);
  }
  return out;
}

struct Window {
  double rms_h = 0, max_h = 0;
  int n = 0;
};

// Horizontal error of nav_<est>.csv against truth.csv (same t_ns grid) in [from, to) s.
Window score(const fsys::path& run, const std::string& est, double from, double to) {
  std::map<long long, std::pair<double, double>> truth;
  for (const auto& r : rows(run / "truth.csv"))
    truth[static_cast<long long>(r[0])] = {r[1], r[2]};
  Window w;
  double se = 0;
  for (const auto& r : rows(run / ("nav_" + est + ".csv"))) {
    const double t = r[0] * 1e-9;
    if (t < from || t >= to) continue;
    const auto it = truth.find(static_cast<long long>(r[0]));
    if (it == truth.end()) continue;
    const double lat = it->second.first * M_PI / 180;
    const double dn = (r[1] - it->second.first) * M_PI / 180 * 6.371e6;
    const double de = (r[2] - it->second.second) * M_PI / 180 * 6.371e6 * std::cos(lat);
    const double h = std::hypot(dn, de);
    se += h * h;
    w.max_h = std::max(w.max_h, h);
    ++w.n;
  }
  w.rms_h = w.n ? std::sqrt(se / w.n) : NAN;
  return w;
}

}  // namespace

TEST(GnssRaw, TightlyCoupledKeepsNavigatingOnThreeSatellitesWhereTheLooseFilterDrifts) {
  fusion::test::testDomain();
  const std::string out =
      (fsys::temp_directory_path() / ("fusion-gnss-raw-" + std::to_string(getpid()))).string();
  fsys::remove_all(out);
  const std::string log = fusion::test::launchToEnd(kLaunch + "/tight_coupling.yaml", out, {}, 180);
  const fsys::path run = fsys::path(out) / "tight_coupling";
  ASSERT_TRUE(fsys::exists(run / "nav_tight.csv")) << log;
  ASSERT_TRUE(fsys::exists(run / "gnss_raw.csv")) << log;
  EXPECT_NE(log.find("gnss_raw: receiver clock started"), std::string::npos) << log;
  EXPECT_NE(log.find("only the 3 highest satellites in view"), std::string::npos) << log;
  // The loose filter loses its fixes in the window and says so; the tight one does not.
  EXPECT_NE(log.find("[all/loose] gnss silent"), std::string::npos) << log;
  EXPECT_EQ(log.find("[all/tight] gnss_raw silent"), std::string::npos) << log;
  const Window tight = score(run, "tight", 70, 130), loose = score(run, "loose", 70, 130);
  std::printf(
      "three satellites, 70..130 s: horizontal RMS tight %.2f m (max %.2f), loose %.2f m "
      "(max %.2f), %d epochs\n",
      tight.rms_h, tight.max_h, loose.rms_h, loose.max_h, tight.n);
  ASSERT_GT(tight.n, 500);
  EXPECT_LT(tight.rms_h, loose.rms_h / 2);
  EXPECT_LT(tight.max_h, 5.0);
  // Whole run, by `fusion evaluate`: both filters scored, the tight one consistent.
  const auto table = fusion::test::evaluateScores(run.string(), 20);
  ASSERT_TRUE(table.count("tight") && table.count("loose"));
  EXPECT_LT(table.at("tight").hor, table.at("loose").hor);
  EXPECT_LT(table.at("tight").nees, 19.0);
  fsys::remove_all(out);
}

// The same vehicle in two processes (sensors apart from the synchronizer and the filters): the
// raw epochs cross processes, and the estimates are byte-identical to the one-process run's.
TEST(GnssRaw, TwoProcessesGiveByteIdenticalTightlyCoupledEstimates) {
  fusion::test::testDomain();
  const std::string base =
      (fsys::temp_directory_path() / ("fusion-gnss-raw-split-" + std::to_string(getpid())))
          .string();
  fsys::remove_all(base);
  fusion::test::launchToEnd(kLaunch + "/tight_coupling.yaml", base + "-one", {}, 180);
  const std::string log =
      fusion::test::launchToEnd(kLaunch + "/tight_coupling_nodes.yaml", base + "-two", {}, 180);
  for (const char* f : {"nav_tight.csv", "nav_loose.csv", "gnss_raw.csv"}) {
    const fsys::path one = fsys::path(base + "-one") / "tight_coupling" / f;
    const fsys::path two = fsys::path(base + "-two") / "tight_coupling" / f;
    ASSERT_TRUE(fsys::exists(two)) << log;
    const std::string a = fusion::test::readFile(one), b = fusion::test::readFile(two);
    EXPECT_GT(a.size(), 1000u) << f;
    EXPECT_TRUE(a == b) << f << " differs between one and two processes";
  }
  fsys::remove_all(base + "-one");
  fsys::remove_all(base + "-two");
}
