// The handheld walk's u-blox log, loosely and tightly coupled on its real raw measurements
// (launch_configs/replay_walk_ubx.yaml, as shipped), RTS-smoothed (`fusion smooth`) and scored
// with `fusion evaluate --reference-quality fixed` against the receiver's RTK-fixed epochs, in
// the three conditions of docs/results.md: continuous, GNSS withheld (15 s, three times), and
// 3 satellites kept (30 s, twice). The single-point fixes the loose filter is given are scored
// the same way. The bounds are stated beside each check with the figures measured when they
// were set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include "launch_to_end.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {

std::string readText(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

struct Estimator {
  double all_m = NAN;         // RMSE over every scored reference epoch
  double from_start_m = NAN;  // mean drift of the gaps, from the error at each gap's start
};
struct Condition {
  double fixes_m = NAN;  // the fixes themselves, from the first estimate on
  Estimator tight, loose, tight_smoothed, loose_smoothed;
  std::string launch_log, evaluation;
};

double number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return NAN;
  return std::stod(m[1].str());
}

Estimator estimator(const std::string& text, const std::string& name) {
  Estimator e;
  e.all_m = number(
      text, "\n" + name + " +with GNSS: RMSE [0-9.]+ m over [0-9]+ epochs, all: ([0-9.]+) m");
  e.from_start_m = number(text, "\n" + name + " +with GNSS: [^\n]*from the start mean ([0-9.]+) m");
  return e;
}

Condition run(const std::string& name, const std::vector<std::string>& sets) {
  const fs::path out =
      fs::temp_directory_path() / ("fusion-walk-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path run_dir = out / "walk";
  std::vector<std::string> s = {
      "components.recorder.parameters.run_name=walk",
      "components.tight.parameters.smoother_file=" + (run_dir / "smoother_tight.bin").string(),
      "components.loose.parameters.smoother_file=" + (run_dir / "smoother_loose.bin").string()};
  s.insert(s.end(), sets.begin(), sets.end());
  Condition c;
  c.launch_log = fusion::test::launchToEnd(
      std::string(FUSION_SOURCE_DIR) + "/launch_configs/replay_walk_ubx.yaml", out.string(), s);
  const std::string smooth = std::string(FUSION_CLI) + " smooth " + run_dir.string() + " > " +
                             (out / "smooth.log").string() + " 2>&1";
  EXPECT_EQ(std::system(smooth.c_str()), 0) << readText((out / "smooth.log").string());
  const std::string eval = std::string(FUSION_CLI) + " evaluate " + run_dir.string() +
                           " --reference gnss_ref.csv --reference-quality fixed > " +
                           (out / "evaluate.txt").string() + " 2>&1";
  EXPECT_EQ(std::system(eval.c_str()), 0) << readText((out / "evaluate.txt").string());
  c.evaluation = "\n" + readText((out / "evaluate.txt").string());
  c.fixes_m =
      number(c.evaluation, "the fixes themselves: [^\n]*from the first estimate on: ([0-9.]+) m");
  c.tight = estimator(c.evaluation, "tight");
  c.loose = estimator(c.evaluation, "loose");
  c.tight_smoothed = estimator(c.evaluation, "tight_smoothed");
  c.loose_smoothed = estimator(c.evaluation, "loose_smoothed");
  std::cout << name << ":" << c.evaluation;
  fs::remove_all(out);
  return c;
}

}  // namespace

TEST(WalkTight, OnRealRawDataTightCouplingIsNeverWorseThanLooseAndFarBetterOnFewSatellites) {
  setenv("FUSION_DOMAIN_ID", std::to_string(fusion::test::testDomain()).c_str(), 1);
  const Condition cont = run("continuous", {});
  const Condition held =
      run("withheld", {"components.gnss.parameters.outages_s=[20, 15, 45, 15, 70, 15]"});
  const Condition few =
      run("few", {"components.gnss.parameters.few_satellites_s=[20, 30, 3, 56, 30, 3]"});
  for (const Condition* c : {&cont, &held, &few}) {
    ASSERT_TRUE(std::isfinite(c->fixes_m) && std::isfinite(c->tight.all_m) &&
                std::isfinite(c->loose.all_m) && std::isfinite(c->tight_smoothed.all_m))
        << c->evaluation;
    // The receiver clock's model holds (clock_frequency_psd_m2ps3 from its measured ramp): no
    // good range is refused, in any condition.
    EXPECT_EQ(c->launch_log.find("gnss_raw_pseudorange_rejected"), std::string::npos)
        << c->launch_log;
  }
  // Continuous (measured: fixes 7.71 m, tight 7.93, loose 7.90, smoothed 7.28 / 7.27). All four
  // satellites' fixes share a 7.3 m eastward error (the 4-satellite sky: RTKLIB's own single
  // point has it too); the forward filters follow it with their lag, the smoothed pass without.
  EXPECT_LT(cont.tight.all_m, cont.loose.all_m + 0.1);
  EXPECT_LT(cont.tight.all_m, cont.fixes_m + 0.5);
  EXPECT_LT(cont.tight_smoothed.all_m, cont.fixes_m - 0.2);
  // GNSS withheld (tight 8.17 m, loose 8.89; drift from each gap's start 2.65 / 2.97 m).
  EXPECT_LT(held.tight.all_m, held.loose.all_m);
  EXPECT_LT(held.tight.from_start_m, held.loose.from_start_m + 0.5);
  EXPECT_LT(held.tight_smoothed.all_m, held.tight.all_m);
  // 3 satellites kept: the loose filter has no fix and dead-reckons, the tight one still fuses
  // three ranges and range rates (tight 9.42 m, loose 14.81; from each window's start 3.10 /
  // 15.11 m).
  EXPECT_LT(few.tight.all_m, 0.8 * few.loose.all_m);
  EXPECT_LT(few.tight.from_start_m, 0.5 * few.loose.from_start_m);
  EXPECT_LT(few.tight.from_start_m, 5.0);
  EXPECT_LT(few.tight_smoothed.all_m, few.tight.all_m);
  // The same with the TCXO's clock model (0.04), too tight for this oscillator's ramp: the clock
  // runs away in the windows and the fourth satellite is refused afterwards while the other three
  // fit; it is re-acquired, with a warning naming it (measured: G27 once; tight 11.6 m, still
  // below loose's 14.8 m; before the re-acquisition rule 23.5 m and 216 refused, no warning).
  const Condition tcxo =
      run("tcxo", {"components.gnss.parameters.few_satellites_s=[20, 30, 3, 56, 30, 3]",
                   "components.tight.parameters.clock_frequency_psd_m2ps3=0.04"});
  EXPECT_NE(tcxo.launch_log.find("refused in 10 epochs in a row while the others fit, "
                                 "re-acquired"),
            std::string::npos)
      << tcxo.launch_log;
  EXPECT_LT(tcxo.tight.all_m, tcxo.loose.all_m);
  EXPECT_LT(tcxo.tight.all_m, 15.0);
}
