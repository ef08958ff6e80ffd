#pragma once
// RTCM 3 (RTCM 10403), streaming: bytes in (any chunking), messages out, resynchronising after
// garbage. A frame is 0xD3, 6 reserved zero bits, a 10-bit length, the message and a CRC-24Q.
// Refused and counted by reason: crc, reserved_bits (the 6 bits not zero: not a frame start),
// short_message (shorter than its type needs); other message types are counted
// (other_messages, and per number "msg_<n>") and skipped.
//
// Decoded: MSM4, MSM5, MSM6 and MSM7 of every system (GPS 1074-1077, GLONASS 1084-1087, Galileo
// 1094-1097, SBAS 1104-1107, QZSS 1114-1117, BeiDou 1124-1127): per satellite and signal the
// pseudorange, carrier phase, Doppler (MSM5/7), C/N0, lock time and half-cycle flag, named by
// their RINEX code; 1019 (GPS ephemeris); 1005 and 1006 (the station's antenna reference
// point). An MSM carries the time of week (GLONASS: the time of day) only; the week comes from
// the caller (a 1019's, or an approximate date).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss::rtcm3 {

/// One signal of one satellite of an MSM; NaN where the message marks a value invalid or does
/// not carry it.
struct MsmSignal {
  int prn = 0;       // the satellite's number in its system (SBAS: 120 + n - 1, QZSS: 193 + ..)
  std::string code;  // RINEX observation code without the type letter: "1C", "2W", "7I"
  double pseudorange_m = kNaN, phase_cycles = kNaN, doppler_hz = kNaN, cn0_dbhz = kNaN;
  double lock_time_s = kNaN;  // the lower bound the lock-time indicator gives
  bool half_cycle = false;    // the half-cycle ambiguity is not resolved
};

struct Msm {
  int message = 0;    // 1074 ..
  char system = 'G';  // RINEX letter
  int type = 4;       // 4..7
  int station = 0;
  double epoch_ms = 0;  // GPS/Galileo/QZSS/SBAS: time of week (ms) of its system; BeiDou: BDT
                        // time of week; GLONASS: time of day (Moscow) in ms, day of week apart
  int glonass_day = 0;
  bool more_follow = false;  // the multiple-message bit: more MSMs of this epoch follow
  std::vector<MsmSignal> signals;
};

struct StationPosition {
  int message = 1005, station = 0;
  double ecef_m[3] = {0, 0, 0};
  double antenna_height_m = 0;  // 1006 only
};

/// A GPS ephemeris of message 1019; its week is the 10-bit one resolved by the decoder against
/// `reference_week` (see Decoder).
struct GpsEphemerisMessage {
  GpsEphemeris eph;
  int week10 = 0;
};

using Message = std::variant<Msm, StationPosition, GpsEphemerisMessage>;

/// The CRC-24Q of RTCM 3 (and SBAS) over `size` bytes.
uint32_t crc24q(const uint8_t* data, std::size_t size);

class Decoder {
 public:
  /// reference_week: a full GPS week near the data (1019's 10-bit week is resolved against it;
  /// <= 0: the era 2048..3071).
  explicit Decoder(int reference_week = 0) : reference_week_(reference_week) {}
  void feed(const uint8_t* data, std::size_t size, std::vector<Message>* out);
  const std::map<std::string, uint64_t>& counts() const { return counts_; }

 private:
  void message(const uint8_t* p, std::size_t n, std::vector<Message>* out);
  int reference_week_;
  std::vector<uint8_t> buf_;
  std::size_t start_ = 0;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace fusion::gnss::rtcm3
