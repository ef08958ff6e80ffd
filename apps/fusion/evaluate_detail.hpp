#pragma once
// What the parts of `fusion evaluate` share (evaluate.cpp: the truth scoring; evaluate_local_
// reference.cpp: a reference in a world frame of its own, aligned; evaluate_attitude.cpp: the
// attitude estimators; evaluate_fixes.cpp: a replay against reference fixes). Nothing else
// includes it.
#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "fusion/estimation/consistency.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/runlog/faults.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/truth.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/sensorlog/csv.hpp"

#include "evaluate.hpp"

namespace fusion::app::evaluate_detail {

namespace fs = std::filesystem;
using nav::Quat;
using nav::Vec3;
using sensorlog::CsvReader;
using sensorlog::Row;
using Truth = runlog::TruthRecord;
using runlog::readTruth;
using runlog::truthAt;

// A reference trajectory in a world frame of its own (motion capture): body position and attitude.
struct LocalRef {
  int64_t t;
  Vec3 p;
  Quat q;
};

std::vector<LocalRef> readLocalReference(const std::string& path);
// The reference at t: linear in position, slerp in attitude, between the samples around t.
bool localRefAt(const std::vector<LocalRef>& ref, int64_t t, LocalRef* o);
// The mean of rotations (quaternions brought onto one hemisphere, averaged, normalized): the
// rotation closest to all of them for small spreads.
Quat meanRotation(const std::vector<Quat>& q);
// The world rotation R_nw (over the window's pairs) and, with body, the body rotation R_rb (from
// the relative motions of every pair) of C_nb(est) = R_nw C_wb(ref) R_rb.
struct RotationFit {
  Quat R_nw = Quat::Identity(), R_rb = Quat::Identity();
  double residual_deg = 0;  // RMS of the rotation left over every pair
  double ref_span_deg = 0;  // the largest angle between the reference's attitudes
};
RotationFit fitRotations(const std::vector<std::pair<Quat, Quat>>& pairs,
                         const std::vector<bool>& in_window, bool body);
std::string describeFit(const std::string& name, const RotationFit& f, bool body);
// The reference as a geodetic truth for one estimator: its world frame rotated and moved onto
// the estimator's NED (origin: the estimator's first epoch in the window) by the mean over the
// window of C_nb(est) C_wb(ref)' and of the position difference. Velocity: central differences.
std::vector<Truth> alignReference(const std::vector<LocalRef>& ref, const fs::path& nav_csv,
                                  const TruthSource& ts, std::string* report);

// One attitude estimator (heading_<name>.csv: heading, roll, pitch and their sigmas) against
// the truth's attitude: geodetic truth as it is, a local reference through its world (and, with
// body_align, body) rotation fitted to this estimator.
struct AttitudeStats {
  std::string name;
  long epochs = 0, within5 = 0, nees_n = 0;
  double se_roll = 0, se_pitch = 0, se_heading = 0, se_angle = 0, nees_heading = 0, nees_tilt = 0;
};
AttitudeStats scoreAttitude(const fs::path& csv, const std::vector<Truth>* truth,
                            const std::vector<LocalRef>* local, const TruthSource& ts,
                            double skip_s, std::string* report);

}  // namespace fusion::app::evaluate_detail
