#pragma once
// The GPS L1 C/A navigation message (LNAV, IS-GPS-200 20.3): a subframe's ten 30-bit words,
// their parity (20.3.5.2), and the broadcast ephemeris (subframes 1-3) and ionosphere
// coefficients (subframe 4 page 18) assembled from them per satellite. Pure: bytes in, records
// out; what is refused is counted by reason.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "fusion/gnss/rinex.hpp"

namespace fusion::gnss {

/// One subframe as ten words of 24 data bits (word 1 first, MSB first), parity removed.
using LnavSubframe = std::array<uint32_t, 10>;

/// Checks the parity of ten 30-bit words (bits 29..0: 24 data bits, then 6 parity bits) as
/// u-blox's RXM-SFRBX gives them: each whole word upright, i.e. as transmitted XOR the previous
/// word's D30* (the data bits are then the source's, and the parity equations hold with
/// D29* = D29 xor D30 of the previous word as given, D30* = 0). The first word's predecessor is
/// the previous subframe's last word, whose D29 and D30 the message makes zero. Gives the data
/// bits; false at the first word whose parity fails (its number in *bad_word).
bool checkLnavParity(const std::array<uint32_t, 10>& words30, LnavSubframe* out, int* bad_word);

/// The full GPS week nearest to `reference` (a receiver's full week) whose value modulo 1024 is
/// `week10`; without a reference (<= 0), the era of weeks 2048..3071 (2019-04-07 to 2038-11-20).
int resolveGpsWeek(int week10, int reference);

/// A URA index (4 bits, LNAV subframe 1 and RTCM 1019) as metres: the nominal value of
/// IS-GPS-200 20.3.3.3.1.3, as RINEX files write the accuracy.
double gpsUraMetres(int index);

/// The subframe ID (1..5) of a subframe's HOW word, 0 if out of range.
int lnavSubframeId(const LnavSubframe& s);

/// Assembles subframes 1-3 of each satellite into an ephemeris once the three agree (IODC's
/// low 8 bits = IODE of subframes 2 and 3), and reads the Klobuchar coefficients of subframe
/// 4 page 18. The 10-bit week of subframe 1 is resolved against a full week near the data's
/// time (the receiver's), so a week-number rollover gives the right week.
class LnavAssembler {
 public:
  /// A subframe of PRN `prn`; `receiver_week` is the full GPS week at about its time (<= 0:
  /// unknown, the subframe waits for none and its ephemeris takes the 10-bit week + 2048).
  /// Returns a new ephemeris when this subframe completed one that differs from the last one
  /// given for that satellite.
  std::optional<GpsEphemeris> add(int prn, const LnavSubframe& s, int receiver_week);
  const KlobucharCoefficients& klobuchar() const { return klobuchar_; }
  bool klobucharChanged() {
    const bool c = klobuchar_changed_;
    klobuchar_changed_ = false;
    return c;
  }
  const std::map<std::string, uint64_t>& counts() const { return counts_; }

 private:
  struct Pending {
    std::optional<LnavSubframe> sf[3];
    std::optional<GpsEphemeris> last;
  };
  std::map<int, Pending> sats_;
  KlobucharCoefficients klobuchar_;
  bool klobuchar_changed_ = false;
  std::map<std::string, uint64_t> counts_;
};

}  // namespace fusion::gnss
