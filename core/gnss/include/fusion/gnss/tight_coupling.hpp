#pragma once
// Tightly coupled INS/GNSS: pseudoranges and range rates fused one satellite at a time into the
// INS error-state filter (nav::InsEkf) with the receiver clock bias and drift as two more states,
// so that two or three satellites still correct the INS where no position fix exists.
//
// Measurement models at the antenna, r_a = r + C_nb l_b (lever arm l_b), line of sight u (antenna
// to satellite, the satellite's position turned by the Earth's rotation during the signal's
// travel), error state true minus estimate:
//   pseudorange  rho = |r_s - r_a| + b           h_p = -u_n, h_psi = u_n x l_n, h_b = 1
//   range rate   rho' = u . (v_s - v_a) + d      h_v = -u_n, h_psi = u_n x (C (w x l_b)), h_d = 1
// Each is gated with 1 dof by the filter. The clock starts from the first epoch's median residual
// against the INS position; an epoch whose residuals all agree on an offset far beyond the
// clock's uncertainty is a receiver clock jump (receivers steer their clocks in millisecond
// steps: 300 km): the clock re-starts there instead of every satellite being rejected.

#include <map>
#include <vector>

#include <Eigen/Core>

#include "fusion/gnss/spp.hpp"
#include "fusion/nav/ins_ekf.hpp"

namespace fusion::gnss {

/// One satellite's measurements, corrected for everything but the receiver's clock and position:
///   pseudorange_m  = P + c dts - c TGD - ionosphere - troposphere
///   range_rate_mps = -lambda D + c dts'
struct RangeObservation {
  int prn = 0;
  Eigen::Vector3d sat_position_ecef_m = Eigen::Vector3d::Zero();  // at transmission
  Eigen::Vector3d sat_velocity_ecef_mps = Eigen::Vector3d::Zero();
  double pseudorange_m = kNaN, pseudorange_variance_m2 = kNaN;
  double range_rate_mps = kNaN, range_rate_variance_m2ps2 = kNaN;
};

/// The observation from raw measurements and the satellite's broadcast state (a GnssRaw record).
RangeObservation correctedObservation(int prn, double pseudorange_m, double pseudorange_var_m2,
                                      double range_rate_mps, double range_rate_var_m2ps2,
                                      const Eigen::Vector3d& sat_position_ecef_m,
                                      const Eigen::Vector3d& sat_velocity_ecef_mps,
                                      double sat_clock_m, double sat_clock_drift_mps,
                                      double group_delay_m, double ionosphere_m,
                                      double troposphere_m);

/// Every satellite of a single-point solution that has a state and a pseudorange (used by the
/// fix or not), as observations with the solution's weights.
std::vector<RangeObservation> observationsFromSpp(const SppSolution& s,
                                                  double range_rate_sigma_mps);

struct TightCouplingConfig {
  double elevation_mask_rad = 10.0 * kGpsPi / 180.0;  // at the filter's own position
  bool use_range_rates = true;
  nav::ReceiverClockNoise clock_noise;
  double initial_clock_bias_sigma_m = 30.0;  // beside the spread of the first residuals
  double initial_clock_drift_sigma_mps = 5.0;
  double clock_jump_sigmas = 10.0;  // a common offset beyond this many innovation sigmas
  // A satellite whose pseudorange (or range rate) the gate refused in this many epochs in a row,
  // while the reset rule never fires because the others pass: the estimate has left that range
  // (it drifted along the direction only this satellite sees, e.g. after a spell with 3). Its
  // next one is re-acquired (the whole covariance scaled by NIS >= 1, then fused) when fewer than
  // 4 other satellites fit: with 4 or more agreeing, the refused one is the likelier outlier.
  int refusals_to_reacquire = 10;
};

/// The refusals in a row per satellite (PRN), kept by the caller from epoch to epoch.
struct RangeRefusals {
  std::map<int, int> pseudorange, range_rate;
};

struct TightCouplingResult {
  int pseudoranges_used = 0, pseudoranges_rejected = 0;
  int range_rates_used = 0, range_rates_rejected = 0;
  int below_mask = 0;
  bool clock_started = false;  // the clock states were switched on by this epoch
  bool clock_jump = false;     // a receiver clock jump re-started them
  bool reset = false;          // the reset rule re-centred the filter on a measurement
  double max_nis = 0;
  // Satellites re-acquired in this epoch (refusals_to_reacquire), with the covariance scale.
  std::vector<std::pair<int, double>> reacquired;
};

/// Fuses one epoch's observations into the filter (which must be initialized). With `refusals`,
/// a satellite refused in refusals_to_reacquire epochs in a row is re-acquired.
TightCouplingResult fuseRanges(nav::InsEkf& filter, const std::vector<RangeObservation>& obs,
                               const TightCouplingConfig& config,
                               RangeRefusals* refusals = nullptr);

}  // namespace fusion::gnss
