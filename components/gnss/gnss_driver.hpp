#pragma once
// The gnss driver's description and conversions, apart from the component (gnss.cpp):
// gnss_spec.cpp holds its schema and launch-file queries, gnss_convert.cpp turns parameters,
// replay rows and receiver solutions into what the component publishes.

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "../common/mcap_topics.hpp"
#include "fusion/gnss/constellation.hpp"
#include "fusion/gnss/receiver_stream.hpp"
#include "fusion/gnss/rinex.hpp"
#include "fusion/gnss/spp.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/sim/sensor_sim.hpp"

namespace fusion::components::gnss_driver {

/// Parameters, topics and the launch-time checks (a RINEX file is read at check time).
runtime::ComponentSpec describe();
/// Source mcap: the fix topic (the ROS 2 NavSatFix or the project's GnssFix) and, when
/// velocity_topic is set, its TwistWithCovarianceStamped topic.
std::vector<McapTopics::Want> mcapWants(const runtime::Params& p);
/// How many components of the launch file read instance `inst`'s raw topic: those that subscribe
/// to it (a synchronizer only when its `streams` name gnss_raw) and the recorders recording it.
int rawReadersExpected(const runtime::LaunchConfig& cfg, const std::string& inst);

/// One fix as published (GnssFix).
struct Fix {
  int64_t t_ns = 0;
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  Eigen::Vector3d vel_ned_mps = Eigen::Vector3d::Zero();  // NaN: no velocity in this fix
  Eigen::Matrix3d pos_cov = Eigen::Matrix3d::Zero(), vel_cov = Eigen::Matrix3d::Zero();  // NED
  int fix_type = 0, num_sats = 0;
};
void fillFix(msg::GnssFix& m, const Fix& f);

/// How replay rows are read (the replay parameters).
struct RowOptions {
  Eigen::Vector3d pos_std_m, vel_std_mps;  // when the row has none
  bool velocity_up = false;                // vel_d column is up (RTKLIB)
  bool rtklib_quality = false;             // fix_type column is RTKLIB's Q
  double alt_offset_m = 0;                 // added to the alt column (geoid height for msl)
  double max_altitude_m = 1e5, max_speed_mps = 2000;
};
RowOptions rowOptions(const runtime::Params& p);
/// The replay table's native column names and the fields' SI factors for the given units.
std::map<std::string, std::string> nativeColumns();
std::map<std::string, double> siFactors(double angle, double length, double speed);
/// The fields of a replay row, in kFields order.
const std::vector<std::string>& fields();
/// One replay row (fields() order) as a fix at t_ns; "" or the rejection's reason, with *why
/// (prefixed by `where`).
std::string fixFromRow(const std::vector<double>& row, int64_t t_ns, const RowOptions& o,
                       const std::string& where, Fix* fix, std::string* why);

/// A simulated receiver's fix (diagonal covariances of its standard deviations, 12 satellites).
Fix fixFromSim(const sim::GnssSample& s);
/// An NMEA receiver's own fix (source nmea) at t_ns: GST's standard deviations when it sent
/// them, else pos_std_m; a velocity from RMC's speed and course (horizontal, vel_std_mps; the
/// vertical unknown: 0 with a 100 m/s sigma), else none. GGA quality 4 is fixed RTK, 5 float.
Fix fixFromReceiver(const gnss::ReceiverFix& f, int64_t t_ns, const RowOptions& o);
/// The receiver's single-point solution as a fix at the true reception time (the receiver's
/// stamp rx_ns minus its clock bias). sol must be valid.
Fix fixFromSolution(const gnss::SppSolution& sol, int64_t rx_ns);
/// One epoch's raw record: every satellite with an ephemeris, health and a pseudorange.
void fillRaw(msg::GnssRaw& m, const gnss::SppSolution& sol, int week, double tow_s,
             int64_t stamp_ns, double range_rate_sigma_mps);

/// The receiver's own solution of its epochs (source rinex, or a constellation): the single-point
/// solution with RAIM, its counts (read from another thread: atomics), and the epoch's raw record.
/// Texts for the log come back from solve().
struct EpochTexts {
  std::string info, warn;  // "" when none
};
class SppReceiver {
 public:
  struct Counts {
    int64_t fixes, no_fix, raim_excluded, raim_failed, raim_unavailable;
  };
  void configure(gnss::RinexNav nav, const gnss::SppConfig& spp, const Eigen::Vector3d& seed);
  /// The epoch e as stamped by the receiver at rx_ns (on the common time base); `where` names it
  /// in the texts. Each valid solution seeds the next.
  /// keep >= 0: only the `keep` highest satellites the full solution used are solved and
  /// published raw (an injected window of few satellites).
  EpochTexts solve(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where, int keep = -1);
  const gnss::SppSolution& solution() const { return sol_; }
  msg::GnssRaw& raw() { return raw_; }  // published as it is (the publisher stamps its header)
  const gnss::RinexNav& navigation() const { return nav_; }
  /// A broadcast ephemeris from the receiver's own stream (source ubx): used from the next
  /// epoch on, as a receiver would.
  void addEphemeris(const gnss::GpsEphemeris& e) { nav_.gps.push_back(e); }
  /// The stream's Klobuchar coefficients, and the ionosphere model to use from now on.
  void setIonosphere(const gnss::KlobucharCoefficients& k, gnss::IonosphereModel model) {
    nav_.klobuchar = k;
    spp_.ionosphere = model;
  }
  Counts counts() const {
    return {fixes_.load(), no_fix_.load(), raim_excluded_.load(), raim_failed_.load(),
            raim_unavailable_.load()};
  }

 private:
  gnss::RinexNav nav_;
  gnss::SppConfig spp_;
  gnss::SppSolution sol_;
  msg::GnssRaw raw_;
  Eigen::Vector3d seed_ = Eigen::Vector3d::Zero();
  std::atomic<int64_t> fixes_{0}, no_fix_{0}, raim_excluded_{0}, raim_failed_{0},
      raim_unavailable_{0};
};

/// Injected windows of a stream, in s after its first epoch, each with a value: outages_s
/// (start, duration pairs: every epoch inside is dropped) and few_satellites_s (start, duration,
/// count triples: each epoch inside keeps its `count` highest satellites).
class EpochWindows {
 public:
  EpochWindows() = default;
  /// `values` in groups of 2 (start, duration; the value 0) or 3 (start, duration, a whole
  /// value 0 .. 64). Throws ConfigError naming `key` for another count of numbers.
  EpochWindows(const std::vector<double>& values, int group, const std::string& key);
  /// The value of the window the epoch at t_ns falls in, -1 outside them all; *changed when
  /// that differs from the epoch before (a window starts or ends).
  int at(int64_t t_ns, bool* changed);

 private:
  struct Window {
    int64_t start_ns, end_ns;
    int value;
  };
  std::vector<Window> windows_;
  int64_t first_ns_ = -1;
  int last_ = -1;
};

/// The antenna's ECEF position and velocity for a true state and the lever arm (body frame).
void antennaEcef(const sim::TruthState& truth, const Eigen::Vector3d& lever_b_m,
                 Eigen::Vector3d* r_e, Eigen::Vector3d* v_e);

/// One log line on what a RINEX replay read and skipped.
std::string rinexSummary(const gnss::RinexObs& obs, const gnss::RinexNav& nav);

/// source rinex: the solver's settings, the leap seconds and the time offset from the parameters
/// and the navigation file. Throws ConfigError (a Klobuchar model the file cannot give, no leap
/// seconds known).
struct RinexSettings {
  gnss::SppConfig spp;
  int leap_seconds = 0;
  int64_t time_offset_ns = 0;
};
RinexSettings rinexSettings(const runtime::Params& p, const gnss::RinexNav& nav,
                            const std::string& name);
/// source sim with a constellation: the simulated sky, and the solver weighted with its noise
/// (no atmosphere, exact orbits and clocks).
gnss::ConstellationConfig constellationConfig(const sim::GnssSimConfig& g);
gnss::SppConfig constellationSpp(const sim::GnssSimConfig& g);

}  // namespace fusion::components::gnss_driver
