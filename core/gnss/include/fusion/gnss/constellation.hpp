#pragma once
// A simulated GPS constellation and receiver: Walker 24/6/1 circular orbits at 55 deg written as
// broadcast ephemerides (so the same ephemeris code serves simulation and real data), and the
// raw measurements of a receiver moving along a truth trajectory: pseudoranges and Dopplers
// from the exact light-time geometry (the Earth turning during the signal's travel), the
// receiver clock's bias and drift as a random process, white measurement noise. No ionosphere
// and no troposphere: the filters are run with those models off.

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "fusion/gnss/ephemeris.hpp"
#include "fusion/gnss/rinex.hpp"
#include "fusion/nav/ins_ekf.hpp"

namespace fusion::gnss {

struct ConstellationConfig {
  GpsTime reference{2300, 0.0};  // toe of every ephemeris, and the scenario start
  int planes = 6;
  int satellites_per_plane = 4;
  double inclination_rad = 55.0 * kGpsPi / 180.0;
  double phase_rad = 0.0;  // rotates the whole constellation (other geometries per seed)
  double elevation_mask_rad = 10.0 * kGpsPi / 180.0;
  double code_sigma_m = 1.0;           // white pseudorange noise
  double range_rate_sigma_mps = 0.05;  // white range-rate noise
  double clock_bias_m = 3.0e4;         // initial receiver clock bias (100 us)
  double clock_drift_mps = 1.5;        // initial drift (5e-9 s/s)
  nav::ReceiverClockNoise clock_noise;
  uint64_t seed = 1;
};

class ConstellationSim {
 public:
  explicit ConstellationSim(const ConstellationConfig& config);
  /// The broadcast ephemerides of the constellation (healthy, URA index 0).
  const RinexNav& navigation() const { return nav_; }

  /// The epoch a receiver at r_e (ECEF, m) moving at v_e (m/s) records at true GPS time
  /// reference + t_s (t_s non-decreasing between calls: the clock advances): stamped with the
  /// receiver's clock, every satellite above the mask with L1 pseudorange and Doppler, at most
  /// max_satellites of them (the highest), all when negative.
  ObsEpoch measure(double t_s, const Eigen::Vector3d& r_e, const Eigen::Vector3d& v_e,
                   int max_satellites = -1);
  /// The receiver clock at the last measure(): bias (m) and drift (m/s).
  double clockBias_m() const { return clock_(0); }

 private:
  ConstellationConfig c_;
  RinexNav nav_;
  std::mt19937_64 rng_;
  Eigen::Vector2d clock_;
  double last_t_s_ = 0;
};

}  // namespace fusion::gnss
