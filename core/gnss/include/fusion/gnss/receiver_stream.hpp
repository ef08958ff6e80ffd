#pragma once
// A receiver's byte stream as what a GNSS driver uses: observation epochs (GPS, for the
// solver and the tightly coupled filter), broadcast ephemerides and ionosphere coefficients as
// they arrive, the receiver's leap seconds, and (NMEA) the receiver's own fixes. One protocol
// per stream: u-blox UBX (ubx.hpp), RTCM 3 (rtcm3.hpp) or NMEA 0183 (nmea.hpp). Pure: bytes in,
// events out, every refusal counted by reason (counts()).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fusion/gnss/gps_lnav.hpp"
#include "fusion/gnss/nmea.hpp"
#include "fusion/gnss/rinex.hpp"
#include "fusion/gnss/rtcm3.hpp"
#include "fusion/gnss/ubx.hpp"

namespace fusion::gnss {

enum class ReceiverProtocol { kUbx, kRtcm3, kNmea };

/// A fix as an NMEA receiver states it: GGA's position (ellipsoidal height: altitude plus geoid
/// separation), RMC's date, speed and course, GST's standard deviations when sent.
struct ReceiverFix {
  int64_t utc_ns = 0;  // ns since 1970 on UTC
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  int quality = 0, num_sats = 0;
  double hdop = kNaN;
  double vel_n_mps = kNaN, vel_e_mps = kNaN;  // from speed and course over ground
  double sigma_lat_m = kNaN, sigma_lon_m = kNaN, sigma_alt_m = kNaN;  // GST
};

struct ReceiverEvent {
  enum class Kind { kEpoch, kEphemeris, kKlobuchar, kFix } kind = Kind::kEpoch;
  ObsEpoch epoch;                   // kEpoch
  int leap_seconds = -1;            // kEpoch: the receiver's GPST - UTC when it states it, else -1
  GpsEphemeris ephemeris;           // kEphemeris
  KlobucharCoefficients klobuchar;  // kKlobuchar
  ReceiverFix fix;                  // kFix
};

class ReceiverStream {
 public:
  /// reference_week: a full GPS week near the data, for what carries a week modulo 1024 or
  /// none (RTCM 3 MSM, 1019); <= 0: the week of the newest ephemeris, else the era 2048..3071.
  ReceiverStream(ReceiverProtocol protocol, int reference_week);
  void feed(const uint8_t* data, std::size_t size, std::vector<ReceiverEvent>* out);
  /// The end of the stream: what is still being assembled (an NMEA epoch) comes out.
  void finish(std::vector<ReceiverEvent>* out);
  /// Refusals and decoded messages by name, the decoder's and the assembly's.
  std::map<std::string, uint64_t> counts() const;

 private:
  void ubxMessage(const ubx::Message& m, std::vector<ReceiverEvent>* out);
  void rtcmMessage(const rtcm3::Message& m, std::vector<ReceiverEvent>* out);
  void nmeaSentence(const nmea::Sentence& s, std::vector<ReceiverEvent>* out);
  void lnav(int prn, const LnavSubframe& sf, std::vector<ReceiverEvent>* out);
  void flushRtcmEpoch(std::vector<ReceiverEvent>* out);
  void flushNmeaEpoch(std::vector<ReceiverEvent>* out);

  ReceiverProtocol protocol_;
  int reference_week_ = 0, week_ = 0;
  ubx::Decoder ubx_;
  ubx::ObservationBuilder obs_;
  rtcm3::Decoder rtcm_;
  nmea::Decoder nmea_;
  LnavAssembler lnav_;
  std::map<std::string, uint64_t> counts_;
  // RTCM 3: the GPS MSM signals of the epoch being assembled.
  double rtcm_epoch_ms_ = -1;
  std::map<int, SatObservation> rtcm_sats_;
  // NMEA: the epoch being assembled (its GGA time), the date from RMC.
  double nmea_utc_s_ = -1;
  std::optional<nmea::Gga> gga_;
  std::optional<nmea::Rmc> rmc_;
  std::optional<nmea::Gst> gst_;
  int year_ = 0, month_ = 0, day_ = 0;
};

}  // namespace fusion::gnss
