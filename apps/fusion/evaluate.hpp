#pragma once
// `fusion evaluate RUN_DIR`: every estimator of a recorded run (nav_<estimator>.csv) against the
// run's truth.csv: position, velocity and attitude RMSE, NEES (9 dof: position, velocity,
// attitude) with its 95 % chi-square interval, samples rejected and CPU per second of data (from
// health_<estimator>.csv); and every attitude estimator (heading_<name>.csv: the ahrs, the
// compass): roll, pitch and heading RMSE, the share of headings within 5 deg, and the heading and
// tilt NEES against the sigmas it published. Prints the tables and writes them to
// RUN_DIR/evaluation.txt.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fusion::app {
/// Returns the table; throws std::runtime_error naming a missing or malformed file. The names of
/// estimators with no epoch to score (an empty nav file, or none inside the truth's span after
/// the skip) go to *no_epochs: the CLI then exits 3.
struct TruthSource {
  /// Empty: RUN_DIR/truth.csv. Else a file: geodetic like truth.csv (lat_deg, lon_deg, alt_m,
  /// vel_n/e/d_mps, qw..qz), or a local reference trajectory (x_m, y_m, z_m, qw..qz of the body in
  /// a world frame of its own, e.g. motion capture; velocity by central differences), whose world
  /// frame is aligned to each estimator's NED over a window (see align_*).
  std::string file;
  /// The alignment window, seconds after the first epoch the estimator and the reference share
  /// (NaN: the first 10 s). Rotation: the mean over the window of C_nb(estimate) C_wb(reference)';
  /// offset: the mean position difference; both reported with the residuals inside the window.
  double align_from_s = NAN, align_to_s = NAN;
  /// A local reference only: also estimate the constant rotation between the reference's body
  /// frame and the estimator's (a motion-capture rigid body is never the IMU's axes), C_nb(est) =
  /// R_nw C_wb(ref) R_rb, by alternating means: R_nw over the window, R_rb over every shared epoch
  /// (so the run must rotate the body; a warning says when it hardly does). Reported.
  bool body_align = false;
};

/// One estimator (nav_<name>.csv) against the truth, over its epochs after the skip.
struct EstimatorScore {
  std::string name;
  long epochs = 0;
  double hor_m = NAN, vert_m = NAN, vel_mps = NAN, att_deg = NAN, yaw_deg = NAN;  // RMSE
  double nees = NAN;          // mean 9-dof NEES (position, velocity, attitude): 9 if consistent
  double in95_percent = NAN;  // epochs inside the chi-square(9) 95 % interval
  double accepted = NAN, rejected = NAN;  // aiding updates (health_<name>.csv; NaN without)
  double cpu_ms_per_s = NAN;              // CPU of the callbacks per second of data
  double nees_pos = NAN, nees_vel = NAN, nees_att = NAN;  // mean 3-dof block NEES: 3
};

/// One attitude estimator (heading_<name>.csv).
struct AttitudeScore {
  std::string name;
  long epochs = 0;
  double roll_deg = NAN, pitch_deg = NAN, heading_deg = NAN, angle_deg = NAN;  // RMSE
  double heading_within_5deg_percent = NAN;
  double nees_heading = NAN, nees_tilt = NAN;  // 1 if consistent
};

/// Horizontal RMSE of each estimator inside one GNSS outage of the scenario (faults.csv).
struct OutageScore {
  int64_t from_ns = 0, to_ns = 0;
  std::vector<std::pair<std::string, double>> hor_m;  // estimators with epochs inside it
};

struct Evaluation {
  std::vector<EstimatorScore> estimators;  // by file name
  std::vector<AttitudeScore> attitude;
  std::vector<OutageScore> gnss_outages;
  std::string text;  // the tables as `fusion evaluate` prints them, from the scores above
  const EstimatorScore* estimator(const std::string& name) const;  // nullptr if absent
  const AttitudeScore* attitudeOf(const std::string& name) const;
};

/// Scores every estimator of the run; writes nothing. Throws like evaluateRun.
Evaluation evaluate(const std::string& run_dir, double skip_s, const TruthSource& truth = {});

/// evaluate(), then RUN_DIR/evaluation.txt; returns the text. Estimators with no epoch go to
/// *no_epochs.
std::string evaluateRun(const std::string& run_dir, double skip_s,
                        std::vector<std::string>* no_epochs = nullptr,
                        const TruthSource& truth = {});

/// A replayed run without truth: every estimator's horizontal position at the GNSS antenna
/// against reference fixes (a recorded GNSS stream, e.g. RTK), the estimate interpolated at each
/// reference fix's time: while the filter had GNSS, over all epochs, and for every gap longer
/// than 5 s in the fixes the filter was given (`gnss.csv` of the run) the error at its last
/// withheld reference fix, the RMS over it and the change from the error before it. The given
/// fixes are scored the same way (first line). The antenna is the estimate plus C_nb * lever arm:
/// `lever` (x, y, z in m, body frame) when given, else the estimator's lever_arm_m in the run's
/// launch.yaml (an integration filter or nav_now: its first local's). Writes RUN_DIR/evaluation.txt
/// too. min_reference_quality > 0 keeps only the reference fixes of that quality rank or better
/// (fixQualityRank: 1 single, 2 float RTK, 3 fixed RTK), e.g. 3: the RTK-fixed epochs only.
std::string evaluateAgainstFixes(const std::string& run_dir, const std::string& reference_csv,
                                 const std::string& used_csv,
                                 const std::vector<double>* lever = nullptr,
                                 int min_reference_quality = 0);
/// A GnssFix fix_type's quality rank: 3 fixed RTK, 2 float RTK, 1 single, 0 none or dead
/// reckoning (4: not a measurement).
int fixQualityRank(int fix_type);
/// "single", "float", "fixed" for the ranks 1..3, "any" otherwise.
const char* fixQualityName(int rank);
}  // namespace fusion::app
