// `fusion evaluate RUN_DIR`: every estimator of a recorded run against its truth or fixes.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "evaluate.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

struct Args {
  std::string run_dir, truth, reference;
  double skip_s = 0;
  std::string align, lever_arm, reference_quality = "any";
  bool body_align = false;
};

int run(const Args& a) {
  if (!a.reference.empty()) {
    const std::vector<double> lever = parseNumberList(a.lever_arm);
    int quality = 0;
    for (int q = 1; q <= 3; ++q)
      if (a.reference_quality == fusion::app::fixQualityName(q)) quality = q;
    fmt::print("{}", fusion::app::evaluateAgainstFixes(a.run_dir, a.reference, "gnss.csv",
                                                       lever.empty() ? nullptr : &lever, quality));
    return 0;
  }
  fusion::app::TruthSource ts;
  ts.file = a.truth;
  ts.body_align = a.body_align;
  if (!a.align.empty()) {
    const std::vector<double> w = parseNumberList(a.align);
    if (!(w[0] >= 0 && w[1] > w[0]))
      throw UsageError("--align needs FROM,TO in s with 0 <= FROM < TO, got '" + a.align + "'");
    ts.align_from_s = w[0];
    ts.align_to_s = w[1];
  }
  std::vector<std::string> empty;
  fmt::print("{}", fusion::app::evaluateRun(a.run_dir, a.skip_s, &empty, ts));
  for (const auto& n : empty)
    fmt::print(stderr,
               "problem: estimator {0} has no epoch to score (nav_{0}.csv empty, or no row "
               "inside the truth's span after --skip)\n",
               n);
  return empty.empty() ? 0 : rt::kExitProblems;
}

}  // namespace

Command addEvaluate(CLI::App& parent) {
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "evaluate", "every estimator against the truth (simulated run) or reference fixes");
  app->add_option("RUN_DIR", a->run_dir, "a recorded run folder")
      ->required()
      ->check(existingDirectory());
  CLI::Option* skip = app->add_option("--skip", a->skip_s,
                                      "leave out the first S seconds of each estimator (default 0)")
                          ->type_name("S")
                          ->check(nonNegative());
  CLI::Option* truth = app->add_option(
      "--truth", a->truth,
      "score against FILE instead of RUN_DIR/truth.csv (any run, replayed ones too): a\n"
      "geodetic truth with truth.csv's columns, or a local reference trajectory (t_ns, x_m,\n"
      "y_m, z_m, qw, qx, qy, qz: the body in a world frame of its own, e.g. motion capture;\n"
      "its body frame taken as the estimator's unless --body-align; velocity by central\n"
      "differences). A local reference's world frame is aligned to each estimator's NED:\n"
      "rotation the mean of C_nb(estimate) C_wb(reference)', offset the mean position\n"
      "difference, over the --align window");
  truth->type_name("FILE");
  app->add_option("--align", a->align,
                  "FROM,TO: the alignment window, seconds after the first epoch estimator and\n"
                  "reference share (default 0,10); the alignment and its residuals are printed\n"
                  "per estimator. Errors inside the window are small by construction: score\n"
                  "after it with --skip")
      ->type_name("FROM,TO")
      ->check(numberList(2, "FROM,TO in s"))
      ->needs(truth);
  app->add_flag("--body-align", a->body_align,
                "a local reference's body frame is not the estimator's (a motion-capture rigid\n"
                "body): also estimate the constant rotation between them, from the relative\n"
                "rotations of epochs apart over the whole run (outliers dropped), then the world\n"
                "rotation over the window; both printed. The run must rotate the body about\n"
                "more than one axis; under 30 deg of rotation in all it warns")
      ->needs(truth);
  CLI::Option* reference = app->add_option(
      "--reference", a->reference,
      "a replayed run without truth: the horizontal position of every estimator at the GNSS\n"
      "antenna against the fixes in RUN_DIR/F (e.g. the untouched RTK stream), the estimate\n"
      "interpolated at each fix's time: while the filter had GNSS, over all epochs, and for\n"
      "every gap longer than 5 s in RUN_DIR/gnss.csv (the fixes the filter was given, with the\n"
      "injected outages) the error at its last withheld fix, its RMS over the gap and its\n"
      "change from the error just before the gap (dead-reckoning drift, free of an error the\n"
      "estimate shares with its fixes). The fixes of gnss.csv are scored too. The antenna: the\n"
      "estimator's lever_arm_m in the run's launch.yaml (master, nav_now: their first local's;\n"
      "a smoothed pass: its filter's), or --lever-arm");
  reference->type_name("F")->excludes(truth)->excludes(skip);
  app->add_option("--lever-arm", a->lever_arm,
                  "X,Y,Z: the GNSS antenna in the body frame (m), for every estimator")
      ->type_name("X,Y,Z")
      ->check(numberList(3, "X,Y,Z in m (body frame)"))
      ->needs(reference);
  app->add_option("--reference-quality", a->reference_quality,
                  "score only against the reference fixes of this quality or better (their\n"
                  "fix_type): fixed (RTK fixed only), float (RTK float or fixed), single, any\n"
                  "(default)")
      ->type_name("Q")
      ->check(CLI::IsMember({"any", "single", "float", "fixed"}))
      ->needs(reference);
  app->footer(
      "Compares every nav_<estimator>.csv of a recorded simulated run with its truth.csv:\n"
      "horizontal, vertical, velocity, attitude and heading RMSE, the mean 9-dof NEES\n"
      "(position, velocity, attitude) and the share of epochs inside its 95 % chi-square\n"
      "interval, the aiding updates accepted and rejected, and the CPU time of each estimator\n"
      "per second of data. Prints the table and writes it to RUN_DIR/evaluation.txt. Every\n"
      "attitude estimator (heading_<name>.csv: the ahrs, the compass) gets a second table:\n"
      "roll, pitch, heading and rotation-angle RMSE, the share of headings within 5 deg, and\n"
      "the heading and tilt NEES against the sigmas it published. Exit 3 when an estimator has\n"
      "no epoch to score.");
  return {app, [a] { return run(*a); }};
}

}  // namespace fusion::cli
