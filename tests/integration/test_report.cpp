// `fusion report` on a recorded run (the federated vehicle with sensor faults,
// tests/launch/faults.yaml): every expected plot is a real PNG image of some size, the page
// shows each one, and the data behind the error plots has the estimator's 3-sigma band. The
// report is asserted on as the struct the tools library returns (fusion::app::Report), and the
// CLI prints exactly its summary.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "launch_to_end.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "report.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;

namespace {}  // namespace

TEST(Report, DrawsTrajectoryErrorsNisAndHealthOfARecordedRun) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-report-" + std::to_string(getpid());
  fsys::remove_all(root);
  fusion::test::launchToEnd(std::string(FUSION_SOURCE_DIR) + "/tests/launch/faults.yaml", root);
  if (HasFailure()) return;
  Process rep({FUSION_CLI, "report", root + "/faults"}, root + "-report.log");
  const auto st = rep.wait(120s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << rep.log();
  const fsys::path out = root + "/faults/report";
  const std::string html = fusion::test::readFile(out / "report.html");
  for (const char* f :
       {"trajectory.png", "errors_master.png", "errors_local_gnss.png", "errors_local_mag.png",
        "nis_local_gnss.png", "nis_local_mag.png", "health.png"}) {
    const std::string png = fusion::test::readFile(out / f);
    EXPECT_GT(png.size(), 10000u) << f << ": too small to hold a plot";
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << f << " is not a PNG";
    EXPECT_NE(html.find(std::string("src='") + f + "'"), std::string::npos) << f;
  }
  EXPECT_NE(html.find("Accuracy and consistency"), std::string::npos);
  EXPECT_TRUE(fusion::test::readFile(out / "gnuplot.log").empty())
      << fusion::test::readFile(out / "gnuplot.log");
  // The data of an error plot: 11 columns (time, track, errors, 3 sigma, heading).
  std::ifstream d(out / "data" / "master.dat");
  std::string line;
  std::getline(d, line);
  std::getline(d, line);
  std::istringstream ls(line);
  int n = 0;
  for (double x; ls >> x;)
    ++n;
  EXPECT_EQ(n, 11) << line;

  // The same report through the library, into the same folder: what the CLI printed is its
  // summary, and the struct says what is there.
  const fusion::app::Report r = fusion::app::report(root + "/faults", "");
  EXPECT_NE(rep.log().find(fusion::app::formatReport(r)), std::string::npos)
      << rep.log() << "\n---\n"
      << fusion::app::formatReport(r);
  EXPECT_EQ(fsys::path(r.out_dir), out);
  EXPECT_EQ(r.estimators, (std::vector<std::string>{"local_gnss", "local_mag", "master"}));
  EXPECT_TRUE(r.has_truth);
  EXPECT_TRUE(r.has_fixes);
  EXPECT_NE(r.accuracy_table.find("master"), std::string::npos) << r.accuracy_table;
  std::vector<std::string> files;
  for (const auto& p : r.plots) {
    files.push_back(p.file);
    EXPECT_FALSE(p.title.empty()) << p.file;
    EXPECT_FALSE(p.caption.empty()) << p.file;
    EXPECT_TRUE(fsys::exists(out / p.file)) << p.file;
  }
  EXPECT_EQ(files,
            (std::vector<std::string>{"trajectory.png", "errors_local_gnss.png",
                                      "errors_local_mag.png", "errors_master.png",
                                      "nis_local_gnss.png", "nis_local_mag.png", "health.png"}));
  for (const char* c : {"local_gnss", "local_mag", "master"})
    EXPECT_NE(std::find(r.components.begin(), r.components.end(), c), r.components.end()) << c;
  fsys::remove_all(root);
}
