#pragma once
// RINEX 2.10/2.11 and 3.0x observation files and GPS navigation files.
//
// Every malformed field is an error that names file:line:column and what was expected. What the
// reader does not use is skipped and counted, never silently: observables of bands or kinds it
// does not know, satellites of other systems, event records (epoch flags 2-6), and navigation
// records of other systems.

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fusion/gnss/gps_time.hpp"

namespace fusion::gnss {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A malformed RINEX file; what() is "file:line:column: problem".
class RinexError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// GPS carrier bands the reader keeps (RINEX band digits 1, 2, 5).
enum class Band { kL1 = 0, kL2 = 1, kL5 = 2 };
inline constexpr int kBandCount = 3;
inline constexpr double kL1Hz = 1575.42e6;
inline constexpr double kL2Hz = 1227.60e6;
inline constexpr double kL5Hz = 1176.45e6;
inline constexpr double kSpeedOfLight_mps = 299792458.0;

/// One band's observables of one satellite at one epoch; NaN where the file has none.
struct Signal {
  double code_m = kNaN;        // pseudorange
  double phase_cycles = kNaN;  // carrier phase
  double doppler_hz = kNaN;    // Doppler (positive when the satellite approaches)
  double cn0_dbhz = kNaN;      // carrier-to-noise density (RINEX S observable, assumed dB-Hz)
  int phase_lli = 0;           // loss-of-lock indicator of the phase (bit 0: cycle slip possible)
  std::string code_type;       // the observable the pseudorange came from ("C1", "C1C", "P2"...)
};

struct SatObservation {
  int prn = 0;  // GPS PRN
  std::array<Signal, kBandCount> band;
  const Signal& l1() const { return band[0]; }
  const Signal& l2() const { return band[1]; }
};

struct ObsEpoch {
  GpsTime time;  // receiver time of the epoch (GPST)
  int flag = 0;  // 0 ok, 1 power failure before this epoch
  double receiver_clock_offset_s = kNaN;
  std::vector<SatObservation> sats;  // GPS satellites only
  int line = 0;                      // file line of the epoch record (for messages)
};

struct RinexObsHeader {
  double version = 0;
  char system = 'G';  // file system letter ('G', 'M' mixed, ...)
  std::string marker_name;
  std::string receiver_type;
  std::string antenna_type;
  std::array<double, 3> approx_position_ecef_m{kNaN, kNaN, kNaN};
  std::array<double, 3> antenna_delta_hen_m{0, 0, 0};  // antenna height, east, north offsets
  double interval_s = kNaN;
  std::vector<std::string> gps_observables;  // observable codes of GPS records, in file order
};

/// What the observation reader read but does not use.
struct RinexObsSkipped {
  std::map<std::string, std::size_t> observables;  // code -> values not used (unknown band/kind)
  std::size_t other_system_satellites = 0;         // satellite records of other systems
  std::size_t event_records = 0;                   // epochs with flags 2-6 (events, headers)
  std::size_t duplicate_codes = 0;                 // values of a band already filled by a
                                                   // preferred observable (e.g. P1 beside C1)
};

struct RinexObs {
  RinexObsHeader header;
  std::vector<ObsEpoch> epochs;
  RinexObsSkipped skipped;
};

/// Reads a RINEX 2.xx or 3.0x observation file. Throws RinexError.
RinexObs readRinexObs(const std::string& path);
/// The same from text (name is used in the messages).
RinexObs parseRinexObs(const std::string& text, const std::string& name);

/// Broadcast GPS ephemeris (IS-GPS-200 subframes 1-3 as RINEX writes them). Angles in radians,
/// times in seconds; `toe`/`toc` carry their weeks.
struct GpsEphemeris {
  int prn = 0;
  GpsTime toc;  // clock reference time
  double af0_s = 0, af1_sps = 0, af2_sps2 = 0;
  double iode = 0, crs_m = 0, delta_n_radps = 0, m0_rad = 0;
  double cuc_rad = 0, e = 0, cus_rad = 0, sqrt_a_sqrtm = 0;
  GpsTime toe;  // ephemeris reference time
  double cic_rad = 0, omega0_rad = 0, cis_rad = 0;
  double i0_rad = 0, crc_m = 0, omega_rad = 0, omega_dot_radps = 0;
  double idot_radps = 0;
  double sv_accuracy_m = 0;  // URA
  int health = 0;            // 0 healthy
  double tgd_s = 0;          // L1/L2 group delay differential
  double iodc = 0;
  double transmission_tow_s = 0;
  double fit_interval_h = 0;  // 0: 4 hours
  int line = 0;               // file line of the record
};

/// Klobuchar ionosphere coefficients of the navigation message (seconds, per semicircle powers).
struct KlobucharCoefficients {
  std::array<double, 4> alpha{};
  std::array<double, 4> beta{};
  bool valid = false;
};

struct RinexNav {
  double version = 0;
  std::vector<GpsEphemeris> gps;
  KlobucharCoefficients klobuchar;
  std::optional<int> leap_seconds;
  std::size_t other_system_records = 0;  // navigation records of other systems, skipped
};

/// Reads a RINEX 2.xx GPS or 3.0x (GPS or mixed) navigation file. Throws RinexError.
RinexNav readRinexNav(const std::string& path);
RinexNav parseRinexNav(const std::string& text, const std::string& name);

}  // namespace fusion::gnss
