#pragma once
// Sensor calibration from logs (the seed's calibration chapter), by least squares:
//
// fitTriad(): the seed's 3-D model   truth = S raw - beta [- a_T (T - T_ref)]
//   S = I + diag(lambda) + misalignments delta (off-diagonal), per axis k one linear problem
//   truth_k = S_k . raw - beta_k [- a_T,k (T - T_ref)] over every sample. Serves a gyro on a
//   rate table (truth: the table rates in the sensor frame) and an accelerometer in static
//   positions (truth: gravity's specific force in the sensor frame, e.g. the six-position test).
//   Standard deviations: sigma0^2 (H'H)^-1 with the residual variance of that axis.
// fitEllipsoid(): magnetometer hard and soft iron. Samples of a constant field in many
//   orientations lie on an ellipsoid (m - c)' A (m - c) = 1; calibrated = S m - beta with
//   S = |B| A^(1/2) (symmetric) and beta = S c maps them onto the sphere |B|. Algebraic fit of
//   the quadric, standard deviations by the delta method.
//
// Each refuses input that cannot determine every parameter and says what is missing: too few
// samples, an axis the manoeuvre did not excite, a temperature that did not vary, samples that
// do not cover the orientations an ellipsoid needs. Never a calibration with nonsense values.

#include <string>
#include <vector>

#include "fusion/estimation/status.hpp"
#include "fusion/sensors/error_model.hpp"

namespace fusion::sensors {

struct TriadFit {
  Mat3 S = Mat3::Identity();
  Vec3 bias = Vec3::Zero();                     // beta, the unit of truth
  Vec3 temperature_coefficient = Vec3::Zero();  // a_T, unit per degC (with_temperature only)
  double reference_temperature_c = 25.0;
  bool with_temperature = false;
  Mat3 S_std = Mat3::Zero();
  Vec3 bias_std = Vec3::Zero(), temperature_coefficient_std = Vec3::Zero();
  Vec3 residual_rms = Vec3::Zero(), residual_max = Vec3::Zero();  // per axis, unit of truth
  long samples = 0;
  /// S and beta as the seed's parameters: scale factor errors lambda = diag(S) - 1, misalignments
  /// d_ij = S_ij.
  TriadErrors errors() const;
};

struct TriadSamples {
  std::vector<Vec3> raw;              // sensor output before calibration
  std::vector<Vec3> truth;            // what a calibrated sensor should read
  std::vector<double> temperature_c;  // empty, or one per sample
};

/// Fits S, beta and (with_temperature) a_T around t_ref. On failure returns the status and puts
/// the reason into *why: kDimensionMismatch (sizes, too few samples), kNonFinite,
/// kRankDeficient (an axis not excited, the temperature not varying).
estimation::Status fitTriad(const TriadSamples& in, bool with_temperature, double t_ref_c,
                            TriadFit* out, std::string* why);

struct EllipsoidFit {
  Mat3 S = Mat3::Identity();   // soft iron (symmetric), calibrated = S m - bias
  Vec3 bias = Vec3::Zero();    // hard iron seen after S: S c
  Vec3 center = Vec3::Zero();  // c, the raw unit
  double field_norm = 0;       // |B| the calibration maps onto
  Mat3 S_std = Mat3::Zero();
  Vec3 bias_std = Vec3::Zero();
  double residual_rms = 0, residual_max = 0;  // | |S m - beta| - |B| |, the unit of |B|
  double min_coverage = 0;  // smallest eigenvalue of the sample directions' scatter (1/3: all)
  long samples = 0;
};

/// Fits hard and soft iron to samples of a field of magnitude field_norm. Refuses
/// (kDimensionMismatch / kRankDeficient, *why says what): fewer than 30 samples, orientations that
/// cover the sphere too little (smallest direction spread below min_coverage, default 0.02), a
/// quadric that is not an ellipsoid.
estimation::Status fitEllipsoid(const std::vector<Vec3>& m, double field_norm, EllipsoidFit* out,
                                std::string* why, double min_coverage = 0.02);

}  // namespace fusion::sensors
