#pragma once
// NMEA 0183, streaming: bytes in (any chunking, binary protocols interleaved), sentences out.
// A sentence is `$` (or `!`), talker and type, comma-separated fields, `*` and two hex digits
// of the XOR of everything between `$` and `*`, then CR LF. Refused and counted by reason:
// checksum (wrong), no_checksum, too_long (over 256 characters, NMEA allows 82), bad_field (a
// number that is not one, a latitude past 90); other sentence types are counted (other_sentences)
// and skipped. Decoded: GGA (fix, quality, satellites, HDOP, altitude and geoid separation), RMC
// (date, validity, speed and course), GST (the position error's standard deviations), VTG (course
// and speed over ground). Any talker (GP, GN, GL, GA, BD...).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace fusion::gnss::nmea {

inline constexpr double kNaN = __builtin_nan("");

struct Gga {
  double utc_s = kNaN;  // seconds of the UTC day
  double lat_deg = kNaN, lon_deg = kNaN;
  int quality = 0;  // 0 invalid, 1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6 dead reckoning
  int num_sats = 0;
  double hdop = kNaN;
  double alt_msl_m = kNaN, geoid_separation_m = kNaN;  // ellipsoidal height = their sum
  double age_s = kNaN;
};
struct Rmc {
  double utc_s = kNaN;
  bool valid = false;  // status A
  double lat_deg = kNaN, lon_deg = kNaN;
  double speed_mps = kNaN, course_deg = kNaN;  // over ground, true
  int year = 0, month = 0, day = 0;
  char mode = 0;  // A autonomous, D differential, R RTK fixed, F RTK float, E estimated, N none
};
struct Gst {
  double utc_s = kNaN;
  double rms_m = kNaN;
  double major_m = kNaN, minor_m = kNaN, orientation_deg = kNaN;
  double sigma_lat_m = kNaN, sigma_lon_m = kNaN, sigma_alt_m = kNaN;
};
struct Vtg {
  double course_deg = kNaN, course_magnetic_deg = kNaN;
  double speed_mps = kNaN;
  char mode = 0;
};
using Sentence = std::variant<Gga, Rmc, Gst, Vtg>;

class Decoder {
 public:
  void feed(const uint8_t* data, std::size_t size, std::vector<Sentence>* out);
  /// Counts by reason and per decoded type ("GGA", ...).
  const std::map<std::string, uint64_t>& counts() const { return counts_; }

 private:
  void sentence(const std::string& s, std::vector<Sentence>* out);
  std::string line_;
  bool in_ = false;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace fusion::gnss::nmea
