#pragma once
// u-blox UBX, streaming: bytes in (any chunking), messages out, resynchronising after garbage.
// A frame is 0xB5 0x62, class, id, a little-endian u16 length, the payload and a Fletcher-8
// checksum over class..payload. What is refused is counted by reason: bytes outside frames
// (garbage_bytes), a checksum error (checksum), a length beyond max_payload (too_long), a
// payload shorter than its message needs (short_payload); frames of other messages are counted
// (other_messages) and skipped. After a bad frame the search goes on from the byte after its
// first sync byte, so a good frame inside the bad one's claimed length is not lost.
//
// Decoded: NAV-PVT (the receiver's own solution), RXM-RAWX (raw measurements, every system and
// signal), RXM-SFRBX (navigation subframes; GPS L1 C/A parity-checked and assembled into
// ephemerides by gps_lnav.hpp), and the older generation's RXM-RAW and RXM-SFRB.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "fusion/gnss/gps_time.hpp"
#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss::ubx {

/// u-blox's GNSS identifiers (gnssId).
enum class System : uint8_t {
  kGps = 0,
  kSbas = 1,
  kGalileo = 2,
  kBeidou = 3,
  kImes = 4,
  kQzss = 5,
  kGlonass = 6,
  kNavic = 7
};
/// The RINEX system letter of a gnssId ('?' when unknown).
char systemLetter(int gnss_id);

struct NavPvt {
  uint32_t itow_ms = 0;
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  uint8_t valid = 0;  // bit 0 date, 1 time, 2 fully resolved
  uint32_t t_acc_ns = 0;
  int32_t nano_ns = 0;
  int fix_type = 0;  // 0 none, 1 DR, 2 2D, 3 3D, 4 GNSS+DR, 5 time only
  uint8_t flags = 0;
  int num_sv = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0, hmsl_m = 0;  // height above the ellipsoid
  double h_acc_m = 0, v_acc_m = 0;
  double vel_n_mps = 0, vel_e_mps = 0, vel_d_mps = 0, ground_speed_mps = 0;
  double heading_deg = 0, speed_acc_mps = 0, heading_acc_deg = 0, pdop = 0;
  bool fixOk() const { return flags & 1; }
  /// 0 no carrier-phase solution, 1 float, 2 fixed.
  int carrierSolution() const { return (flags >> 6) & 3; }
};

struct RawMeasurement {
  int gnss_id = 0, sv_id = 0, sig_id = 0, freq_id = 0;
  double pseudorange_m = 0, carrier_phase_cycles = 0, doppler_hz = 0;
  double cn0_dbhz = 0;
  double lock_time_s = 0;
  int pr_stdev = 0, cp_stdev = 0, do_stdev = 0;  // the receiver's 4-bit indices
  uint8_t trk_stat = 0;  // bit 0 pseudorange valid, 1 carrier phase valid, 2 half cycle
                         // valid, 3 half cycle subtracted
  bool pseudorangeValid() const { return trk_stat & 1; }
  bool phaseValid() const { return trk_stat & 2; }
};

/// RXM-RAWX (and RXM-RAW as the same: its signals all GPS L1 C/A).
struct RawEpoch {
  GpsTime time;  // receiver time of the measurements
  int leap_s = 0;
  uint8_t rec_stat = 0;         // bit 0 leap seconds valid, 1 clock reset
  bool old_generation = false;  // from RXM-RAW
  std::vector<RawMeasurement> meas;
};

/// RXM-SFRBX: one navigation subframe or page as the receiver gives its words.
struct NavSubframe {
  int gnss_id = 0, sv_id = 0, sig_id = 0, freq_id = 0;
  bool words_have_parity = true;  // SFRBX GPS: 30-bit words; SFRB: 24 data bits only
  std::vector<uint32_t> words;
};

using Message = std::variant<NavPvt, RawEpoch, NavSubframe>;

class Decoder {
 public:
  explicit Decoder(std::size_t max_payload = 16384) : max_payload_(max_payload) {}
  /// Decodes what `data` completes; partial frames wait for the next call.
  void feed(const uint8_t* data, std::size_t size, std::vector<Message>* out);
  /// Counts by reason (see above) and per decoded message name ("NAV-PVT", ...).
  const std::map<std::string, uint64_t>& counts() const { return counts_; }
  uint64_t bytesFed() const { return fed_; }

 private:
  void frame(uint8_t cls, uint8_t id, const uint8_t* p, std::size_t n, std::vector<Message>* out);
  std::size_t max_payload_;
  std::vector<uint8_t> buf_;
  std::size_t start_ = 0;
  uint64_t fed_ = 0;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace fusion::gnss::ubx

namespace fusion::gnss::ubx {

/// RXM-RAWX (or RXM-RAW) epochs as the observation epochs the solver and the tightly coupled
/// filter take (rinex.hpp's ObsEpoch: GPS, bands L1/L2/L5), keeping the other systems' counts.
/// GPS L1 C/A -> L1 "C1C"; L2 CL/CM -> L2 "C2L"/"C2S"; L5 I/Q -> L5 "C5I"/"C5Q". A pseudorange
/// or phase the receiver marks invalid is NaN (phase also when its deviation index is above 5,
/// RTKLIB's rule). Loss of lock: bit 0 when the lock time restarted (zero, or shorter than the
/// epoch before), bit 1 when the half cycle is not resolved.
class ObservationBuilder {
 public:
  ObsEpoch epoch(const RawEpoch& e);
  /// Measurements per system letter that are not GPS (decoded, counted, not used).
  const std::map<char, uint64_t>& otherSystems() const { return other_; }

 private:
  std::map<std::pair<int, int>, double> lock_;  // (sv, signal) -> last lock time
  std::map<char, uint64_t> other_;
};

}  // namespace fusion::gnss::ubx
