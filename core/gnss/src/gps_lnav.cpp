#include "fusion/gnss/gps_lnav.hpp"

#include <cmath>

#include "fusion/gnss/ephemeris.hpp"

namespace fusion::gnss {

namespace {

// Bits of a subframe, 1-based as IS-GPS-200 numbers them: bit b of word w (1..24 of its data).
uint32_t bitsU(const LnavSubframe& s, int word, int bit, int len) {
  uint32_t v = 0;
  for (int i = 0; i < len; ++i) {
    const int pos = (word - 1) * 24 + (bit - 1) + i;  // 0-based over the 240 data bits
    const uint32_t w = s[static_cast<std::size_t>(pos / 24)];
    v = (v << 1) | ((w >> (23 - pos % 24)) & 1u);
  }
  return v;
}
int32_t bitsS(const LnavSubframe& s, int word, int bit, int len) {
  const uint32_t u = bitsU(s, word, bit, len);
  return (u & (1u << (len - 1))) ? static_cast<int32_t>(u | ~((1u << len) - 1))
                                 : static_cast<int32_t>(u);
}
// A field split over two words: the high part at (w1, b1, l1), the low at (w2, 1, l2).
uint32_t splitU(const LnavSubframe& s, int w1, int b1, int l1, int w2, int l2) {
  return (bitsU(s, w1, b1, l1) << l2) | bitsU(s, w2, 1, l2);
}
int32_t splitS(const LnavSubframe& s, int w1, int b1, int l1, int w2, int l2) {
  const uint32_t u = splitU(s, w1, b1, l1, w2, l2);
  const int len = l1 + l2;
  if (len >= 32) return static_cast<int32_t>(u);
  return (u & (1u << (len - 1))) ? static_cast<int32_t>(u | ~((1u << len) - 1))
                                 : static_cast<int32_t>(u);
}
double p2(int e) {
  return std::ldexp(1.0, e);
}

}  // namespace

double gpsUraMetres(int i) {
  // 2^(1+N/2) for N <= 6, one decimal; 2^(N-2) above.
  static const double kUra[] = {2.0,  2.8,   4.0,   5.7,   8.0,    11.3,   16.0,   32.0,
                                64.0, 128.0, 256.0, 512.0, 1024.0, 2048.0, 4096.0, 8192.0};
  return i >= 0 && i < 16 ? kUra[i] : 8192.0;
}

int resolveGpsWeek(int week10, int reference) {
  if (reference <= 0) return week10 + 2048;
  int w = reference - ((reference - week10) % 1024 + 1024) % 1024;
  if (reference - w > 512) w += 1024;
  return w;
}

bool checkLnavParity(const std::array<uint32_t, 10>& words30, LnavSubframe* out, int* bad_word) {
  // D25..D30 from d1..d24 and the previous word's D29*, D30* (20.3.5.2, table 20-XIV).
  static const uint32_t kMasks[6] = {0xEC7CD2u, 0x763E69u, 0xBB1F34u,
                                     0x5D8F9Au, 0xAEC7CDu, 0x2DEA27u};
  static const bool kUsesD30[6] = {false, true, false, true, true, false};  // else D29*
  uint32_t d29 = 0, d30 = 0;
  for (int w = 0; w < 10; ++w) {
    const uint32_t word = words30[static_cast<std::size_t>(w)] & 0x3FFFFFFFu;
    const uint32_t data = word >> 6;
    uint32_t parity = 0;
    for (int k = 0; k < 6; ++k) {
      const uint32_t x = static_cast<uint32_t>(__builtin_popcount(data & kMasks[k]) & 1) ^
                         (kUsesD30[k] ? d30 : d29);
      parity = (parity << 1) | x;
    }
    if (parity != (word & 0x3Fu)) {
      if (bad_word) *bad_word = w + 1;
      return false;
    }
    (*out)[static_cast<std::size_t>(w)] = data;
    // The next word is as upright as this one: its D29* is this word's D29 and D30 as sent,
    // which were both flipped by this word's own D30*: their sum is the same either way.
    d29 = ((word >> 1) ^ word) & 1u;
    d30 = 0;
  }
  return true;
}

int lnavSubframeId(const LnavSubframe& s) {
  const int id = static_cast<int>(bitsU(s, 2, 20, 3));
  return id >= 1 && id <= 5 ? id : 0;
}

std::optional<GpsEphemeris> LnavAssembler::add(int prn, const LnavSubframe& s, int receiver_week) {
  const int id = lnavSubframeId(s);
  if (bitsU(s, 1, 1, 8) != 0x8B) {
    ++counts_["lnav_bad_preamble"];
    return std::nullopt;
  }
  if (id == 0) {
    ++counts_["lnav_bad_subframe_id"];
    return std::nullopt;
  }
  ++counts_["lnav_subframes"];
  if (id == 4) {
    // Page 18 (SV ID 56): the ionosphere and UTC parameters.
    if (bitsU(s, 3, 3, 6) == 56) {
      KlobucharCoefficients k;
      k.alpha = {bitsS(s, 3, 9, 8) * p2(-30), bitsS(s, 3, 17, 8) * p2(-27),
                 bitsS(s, 4, 1, 8) * p2(-24), bitsS(s, 4, 9, 8) * p2(-24)};
      k.beta = {bitsS(s, 4, 17, 8) * p2(11), bitsS(s, 5, 1, 8) * p2(14), bitsS(s, 5, 9, 8) * p2(16),
                bitsS(s, 5, 17, 8) * p2(16)};
      k.valid = true;
      if (!klobuchar_.valid || k.alpha != klobuchar_.alpha || k.beta != klobuchar_.beta) {
        klobuchar_ = k;
        klobuchar_changed_ = true;
      }
    }
    return std::nullopt;
  }
  if (id == 5) return std::nullopt;
  Pending& p = sats_[prn];
  p.sf[id - 1] = s;
  if (!p.sf[0] || !p.sf[1] || !p.sf[2]) return std::nullopt;
  const LnavSubframe& a = *p.sf[0];
  const LnavSubframe& b = *p.sf[1];
  const LnavSubframe& c = *p.sf[2];
  const uint32_t iodc = (bitsU(a, 3, 23, 2) << 8) | bitsU(a, 8, 1, 8);
  const uint32_t iode2 = bitsU(b, 3, 1, 8), iode3 = bitsU(c, 10, 1, 8);
  if (iode2 != iode3 || (iodc & 0xFF) != iode2) {
    ++counts_["lnav_iode_mismatch"];  // a new set being sent: wait for its other subframes
    return std::nullopt;
  }
  GpsEphemeris e;
  e.prn = prn;
  const int week = resolveGpsWeek(static_cast<int>(bitsU(a, 3, 1, 10)), receiver_week);
  e.sv_accuracy_m = gpsUraMetres(static_cast<int>(bitsU(a, 3, 13, 4)));
  e.health = static_cast<int>(bitsU(a, 3, 17, 6));
  e.tgd_s = bitsS(a, 7, 17, 8) * p2(-31);
  e.iodc = iodc;
  const double toc = bitsU(a, 8, 9, 16) * 16.0;
  e.af2_sps2 = bitsS(a, 9, 1, 8) * p2(-55);
  e.af1_sps = bitsS(a, 9, 9, 16) * p2(-43);
  e.af0_s = bitsS(a, 10, 1, 22) * p2(-31);
  e.iode = iode2;
  e.crs_m = bitsS(b, 3, 9, 16) * p2(-5);
  e.delta_n_radps = bitsS(b, 4, 1, 16) * p2(-43) * kGpsPi;
  e.m0_rad = splitS(b, 4, 17, 8, 5, 24) * p2(-31) * kGpsPi;
  e.cuc_rad = bitsS(b, 6, 1, 16) * p2(-29);
  e.e = splitU(b, 6, 17, 8, 7, 24) * p2(-33);
  e.cus_rad = bitsS(b, 8, 1, 16) * p2(-29);
  e.sqrt_a_sqrtm = splitU(b, 8, 17, 8, 9, 24) * p2(-19);
  const double toe = bitsU(b, 10, 1, 16) * 16.0;
  e.fit_interval_h = bitsU(b, 10, 17, 1) ? 6.0 : 4.0;  // fit flag 1: more than 4 hours
  e.cic_rad = bitsS(c, 3, 1, 16) * p2(-29);
  e.omega0_rad = splitS(c, 3, 17, 8, 4, 24) * p2(-31) * kGpsPi;
  e.cis_rad = bitsS(c, 5, 1, 16) * p2(-29);
  e.i0_rad = splitS(c, 5, 17, 8, 6, 24) * p2(-31) * kGpsPi;
  e.crc_m = bitsS(c, 7, 1, 16) * p2(-5);
  e.omega_rad = splitS(c, 7, 17, 8, 8, 24) * p2(-31) * kGpsPi;
  e.omega_dot_radps = bitsS(c, 9, 1, 24) * p2(-43) * kGpsPi;
  e.idot_radps = bitsS(c, 10, 9, 14) * p2(-43) * kGpsPi;
  // The HOW's TOW count is the start of the next subframe; subframe 1 was sent 6 s before it.
  const double tow = bitsU(a, 2, 1, 17) * 6.0;
  e.transmission_tow_s = tow - 6.0 < 0 ? tow - 6.0 + kSecondsPerWeek : tow - 6.0;
  // toe and toc within half a week of the transmission (a set sent before a week's end may
  // refer to the next week).
  auto near = [&](double t) {
    GpsTime g{week, t};
    const double d = t - e.transmission_tow_s;
    if (d > kSecondsPerWeek / 2) g.week -= 1;
    if (d < -kSecondsPerWeek / 2) g.week += 1;
    return g;
  };
  e.toe = near(toe);
  e.toc = near(toc);
  if (p.last && p.last->iode == e.iode && p.last->iodc == e.iodc &&
      p.last->toe.week == e.toe.week && p.last->toe.tow_s == e.toe.tow_s)
    return std::nullopt;
  p.last = e;
  ++counts_["lnav_ephemerides"];
  return e;
}

}  // namespace fusion::gnss
