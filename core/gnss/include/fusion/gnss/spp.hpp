#pragma once
// Single-point positioning from one epoch of pseudoranges (and Dopplers): iterated weighted least
// squares for the receiver position and clock bias, elevation-dependent weights, broadcast
// ionosphere (or the dual-frequency combination), Saastamoinen troposphere, the Earth's rotation
// during signal travel, DOPs, receiver autonomous integrity monitoring (a chi-square test of the
// weighted residuals with exclusion of one satellite), and velocity + clock drift from Dopplers.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fusion/gnss/atmosphere.hpp"
#include "fusion/gnss/ephemeris.hpp"
#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss {

enum class IonosphereModel {
  kNone,           // no correction (metres of error by day)
  kKlobuchar,      // broadcast model, single frequency (L1)
  kDualFrequency,  // ionosphere-free combination of L1 and L2 pseudoranges (needs both)
};
enum class TroposphereModel { kNone, kSaastamoinen };

struct SppConfig {
  double elevation_mask_rad = 15.0 * kGpsPi / 180.0;
  IonosphereModel ionosphere = IonosphereModel::kKlobuchar;
  TroposphereModel troposphere = TroposphereModel::kSaastamoinen;
  double relative_humidity = 0.7;  // of the standard atmosphere of the troposphere model
  // Pseudorange noise (one frequency): sigma(el)^2 = floor^2 + elevation^2 / sin(el) (the form
  // RTKLIB uses; with its defaults and the terms below this solver reproduces its solutions).
  double code_sigma_floor_m = 0.3;
  double code_sigma_elevation_m = 0.3;
  // Errors of the corrections, added to the variance: a fraction of the Klobuchar delay, the
  // Saastamoinen model's zenith error mapped by 1 / (sin el + 0.1), the inter-code bias (C1
  // against the P code the clock is referred to).
  double ionosphere_model_error_fraction = 0.5;
  double troposphere_model_sigma_m = 0.3;
  double code_bias_sigma_m = 0.3;
  // The broadcast URA in every pseudorange's variance (the orbit and clock error); false only
  // where they are exact (a simulated constellation).
  bool ura_in_weights = true;
  // Range-rate (Doppler) noise at zenith; other elevations scale as the pseudorange's.
  double range_rate_sigma_mps = 0.1;
  bool raim = true;
  double raim_false_alarm_probability = 1e-3;  // per epoch, of the chi-square residual test
  // When several single exclusions make the residuals consistent, the best is excluded only if
  // its chi-square is below the next best's by this much (a likelihood ratio of e for 2).
  double raim_identification_margin = 2.0;
  double max_gdop = 30.0;
  int max_iterations = 10;
  double max_ephemeris_age_s = 7200.0;
};

/// Why a satellite of the epoch was used or not.
enum class SatelliteUse {
  kUsed,
  kNoEphemeris,     // no broadcast ephemeris within max_ephemeris_age_s
  kUnhealthy,       // ephemeris health flag set
  kNoPseudorange,   // no L1 code (or no L2 code for the dual-frequency combination)
  kBelowMask,       // below the elevation mask
  kExcludedByRaim,  // the integrity test excluded it
};
const char* satelliteUseName(SatelliteUse u);

struct SppSatellite {
  int prn = 0;
  SatelliteUse use = SatelliteUse::kNoEphemeris;
  double elevation_rad = kNaN, azimuth_rad = kNaN;
  double pseudorange_m = kNaN;  // as measured (L1, or the ionosphere-free combination)
  double residual_m = kNaN;     // measured minus modelled, at the solution
  double sigma_m = kNaN;        // a-priori standard deviation used in the weights
  // The smallest error on this satellite alone that the integrity test detects with probability
  // 1 - raim_false_alarm_probability (Baarda's w-test bound: sigma (z_fa + z_md) / sqrt(r), r
  // its redundancy number 1 - h_ii). Larger than the error: RAIM cannot see it in this geometry.
  double minimal_detectable_bias_m = kNaN;
  double ionosphere_m = 0, troposphere_m = 0;  // modelled delays
  double group_delay_m = 0;                    // c * TGD applied (single frequency)
  SatelliteState state;                        // at transmission, in ECEF at transmission
  double range_rate_mps = kNaN;                // -lambda * Doppler
  double cn0_dbhz = kNaN;                      // L1 carrier-to-noise density, if the file has it
  double range_rate_residual_mps = kNaN;
  bool range_rate_used = false;
};

enum class RaimResult {
  kOff,          // not asked for
  kUnavailable,  // 4 satellites: no redundancy to test
  kPassed,       // the residuals are consistent with their variances
  kExcluded,     // failed, and passed again without one satellite (excluded_prn)
  kFailed,       // failed, and no single exclusion passes, or several pass and none is clearly
                 // the likeliest (the faulty satellite cannot be identified), or too few
                 // satellites to exclude
};
const char* raimResultName(RaimResult r);

struct Dops {
  double gdop = kNaN, pdop = kNaN, hdop = kNaN, vdop = kNaN, tdop = kNaN;
};

struct SppSolution {
  bool valid = false;
  std::string problem;  // why the solution is not valid
  GpsTime time;         // receiver time of the epoch
  Eigen::Vector3d position_ecef_m = Eigen::Vector3d::Zero();
  double clock_bias_m = 0;                               // receiver clock offset times c
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  // x, y, z, clock (m^2)
  bool velocity_valid = false;
  Eigen::Vector3d velocity_ecef_mps = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0;
  Eigen::Matrix4d velocity_covariance = Eigen::Matrix4d::Zero();  // vx, vy, vz, drift
  Dops dops;
  int iterations = 0;
  int satellites_used = 0;
  double chi_square = kNaN;  // weighted sum of squared residuals at the solution
  int dof = 0;               // satellites used minus 4
  double chi_square_threshold = kNaN;
  RaimResult raim = RaimResult::kOff;
  int excluded_prn = 0;
  bool raim_ambiguous = false;           // failed because several single exclusions pass
  double raim_chi_square_before = kNaN;  // of the full set, when one was excluded
  std::vector<SppSatellite> satellites;

  /// Position covariance rotated to the local NED frame at the solution (m^2).
  Eigen::Matrix3d positionCovarianceNed() const;
  /// Velocity in NED and its covariance.
  Eigen::Vector3d velocityNed() const;
  Eigen::Matrix3d velocityCovarianceNed() const;
};

/// Solves one epoch. `initial_ecef_m` seeds the iteration (zero: the Earth's centre; the mask and
/// the atmosphere start once the iterate is near the surface).
SppSolution solveSpp(const ObsEpoch& epoch, const RinexNav& nav, const SppConfig& config,
                     const Eigen::Vector3d& initial_ecef_m = Eigen::Vector3d::Zero());

/// The epoch with only the `count` satellites of the highest elevation among those `sol` (a
/// solution of the same epoch) used: a receiver's sky cut down to a few satellites on real
/// data, as a simulated constellation's few_satellites window does. Satellites without an
/// elevation in `sol` go last.
ObsEpoch keepHighestSatellites(const ObsEpoch& epoch, const SppSolution& sol, int count);

}  // namespace fusion::gnss
