#include "fusion/gnss/rtcm3.hpp"

#include <cmath>

#include "fusion/gnss/ephemeris.hpp"
#include "fusion/gnss/gps_lnav.hpp"

namespace fusion::gnss::rtcm3 {

namespace {

uint64_t bitsU(const uint8_t* p, std::size_t pos, int len) {
  uint64_t v = 0;
  for (int i = 0; i < len; ++i) {
    const std::size_t b = pos + static_cast<std::size_t>(i);
    v = (v << 1) | ((p[b / 8] >> (7 - b % 8)) & 1u);
  }
  return v;
}
int64_t bitsS(const uint8_t* p, std::size_t pos, int len) {
  const uint64_t u = bitsU(p, pos, len);
  return (u >> (len - 1)) & 1 ? static_cast<int64_t>(u) - (int64_t{1} << len)
                              : static_cast<int64_t>(u);
}
double p2(int e) {
  return std::ldexp(1.0, e);
}

constexpr double kC = kSpeedOfLight_mps;

// RINEX codes of the MSM signal IDs 1..32 per system (RTCM 10403.x, the MSM signal tables).
const char* const kGps[32] = {"",   "1C", "1P", "1W", "",   "",   "", "2C", "2P", "2W", "",
                              "",   "",   "",   "2S", "2L", "2X", "", "",   "",   "",   "5I",
                              "5Q", "5X", "",   "",   "",   "",   "", "1S", "1L", "1X"};
const char* const kGlonass[32] = {"", "1C", "1P", "", "", "", "", "2C", "2P", "", "",
                                  "", "",   "",   "", "", "", "", "",   "",   "", "",
                                  "", "",   "",   "", "", "", "", "",   "",   ""};
const char* const kGalileo[32] = {"",   "1C", "1A", "1B", "1X", "1Z", "",   "6C", "6A", "6B", "6X",
                                  "6Z", "",   "7I", "7Q", "7X", "",   "8I", "8Q", "8X", "",   "5I",
                                  "5Q", "5X", "",   "",   "",   "",   "",   "",   "",   ""};
const char* const kSbas[32] = {"",   "1C", "", "", "", "", "", "", "", "", "",
                               "",   "",   "", "", "", "", "", "", "", "", "5I",
                               "5Q", "5X", "", "", "", "", "", "", "", ""};
const char* const kQzss[32] = {"",   "1C", "", "",   "",   "",   "", "",   "6S", "6L", "6X",
                               "",   "",   "", "2S", "2L", "2X", "", "",   "",   "",   "5I",
                               "5Q", "5X", "", "",   "",   "",   "", "1S", "1L", "1X"};
const char* const kBeidou[32] = {"", "2I", "2Q", "2X", "",   "", "", "6I", "6Q", "6X", "",
                                 "", "",   "7I", "7Q", "7X", "", "", "",   "",   "",   "",
                                 "", "",   "",   "",   "",   "", "", "",   "",   ""};

// The carrier frequency of a system's band digit (GLONASS: of its frequency channel k).
double frequency(char sys, char band, int glonass_k) {
  switch (sys) {
    case 'R':
      if (glonass_k < -7 || glonass_k > 6) return kNaN;
      return band == '1'   ? 1602e6 + glonass_k * 0.5625e6
             : band == '2' ? 1246e6 + glonass_k * 0.4375e6
                           : kNaN;
    case 'C':
      return band == '2' ? 1561.098e6 : band == '6' ? 1268.52e6 : band == '7' ? 1207.14e6 : kNaN;
    case 'E':
      return band == '1'   ? 1575.42e6
             : band == '5' ? 1176.45e6
             : band == '6' ? 1278.75e6
             : band == '7' ? 1207.14e6
             : band == '8' ? 1191.795e6
                           : kNaN;
    default:  // G, J, S
      return band == '1'   ? 1575.42e6
             : band == '2' ? 1227.60e6
             : band == '5' ? 1176.45e6
             : band == '6' ? 1278.75e6
                           : kNaN;
  }
}

// The lock time the indicator gives at least (DF402, 4 bits; DF407, 10 bits), s.
double lockTime4(int i) {
  return i == 0 ? 0 : std::ldexp(1.0, i + 4) * 1e-3;
}
double lockTime10(int i) {
  if (i < 64) return i * 1e-3;
  if (i < 96) return (2 * i - 64) * 1e-3;
  if (i < 128) return (4 * i - 256) * 1e-3;
  if (i < 160) return (8 * i - 768) * 1e-3;
  if (i < 192) return (16 * i - 2048) * 1e-3;
  if (i < 224) return (32 * i - 5120) * 1e-3;
  if (i < 256) return (64 * i - 12288) * 1e-3;
  if (i < 288) return (128 * i - 28672) * 1e-3;
  if (i < 320) return (256 * i - 65536) * 1e-3;
  if (i < 352) return (512 * i - 147456) * 1e-3;
  if (i < 384) return (1024 * i - 327680) * 1e-3;
  if (i < 416) return (2048 * i - 720896) * 1e-3;
  if (i < 448) return (4096 * i - 1572864) * 1e-3;
  if (i < 480) return (8192 * i - 3407872) * 1e-3;
  if (i < 512) return (16384 * i - 7340032) * 1e-3;
  if (i < 544) return (32768 * i - 15728640) * 1e-3;
  if (i < 576) return (65536 * i - 33554432) * 1e-3;
  if (i < 608) return (131072 * i - 71303168) * 1e-3;
  if (i < 640) return (262144 * i - 150994944) * 1e-3;
  if (i < 672) return (524288 * i - 318767104) * 1e-3;
  if (i < 704) return (1048576 * i - 671088640) * 1e-3;
  return 67108864 * 1e-3 * 1.0;
}

}  // namespace

uint32_t crc24q(const uint8_t* data, std::size_t size) {
  uint32_t crc = 0;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= static_cast<uint32_t>(data[i]) << 16;
    for (int b = 0; b < 8; ++b) {
      crc <<= 1;
      if (crc & 0x1000000u) crc ^= 0x1864CFBu;
    }
  }
  return crc & 0xFFFFFFu;
}

void Decoder::feed(const uint8_t* data, std::size_t size, std::vector<Message>* out) {
  if (start_ > 0 && start_ >= buf_.size() / 2) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buf_.insert(buf_.end(), data, data + size);
  for (;;) {
    std::size_t i = start_;
    while (i < buf_.size() && buf_[i] != 0xD3)
      ++i;
    if (i > start_) counts_["garbage_bytes"] += i - start_;
    start_ = i;
    if (buf_.size() - start_ < 3) return;
    const uint8_t* h = buf_.data() + start_;
    if (h[1] & 0xFC) {
      ++counts_["reserved_bits"];
      ++counts_["garbage_bytes"];
      ++start_;
      continue;
    }
    const std::size_t len = (static_cast<std::size_t>(h[1] & 3) << 8) | h[2];
    if (buf_.size() - start_ < len + 6) return;
    const uint32_t crc = (static_cast<uint32_t>(h[3 + len]) << 16) |
                         (static_cast<uint32_t>(h[4 + len]) << 8) | h[5 + len];
    if (crc24q(h, len + 3) != crc) {
      ++counts_["crc"];
      ++counts_["garbage_bytes"];
      ++start_;
      continue;
    }
    message(h + 3, len, out);
    start_ += len + 6;
  }
}

void Decoder::message(const uint8_t* p, std::size_t n, std::vector<Message>* out) {
  if (n < 2) {
    ++counts_["short_message"];
    return;
  }
  const int number = static_cast<int>(bitsU(p, 0, 12));
  const std::size_t bits = n * 8;
  auto need = [&](std::size_t b) {
    if (bits >= b) return true;
    ++counts_["short_message"];
    return false;
  };
  if (number == 1005 || number == 1006) {
    if (!need(number == 1005 ? 152 : 168)) return;
    StationPosition s;
    s.message = number;
    s.station = static_cast<int>(bitsU(p, 12, 12));
    s.ecef_m[0] = bitsS(p, 34, 38) * 1e-4;
    s.ecef_m[1] = bitsS(p, 74, 38) * 1e-4;
    s.ecef_m[2] = bitsS(p, 114, 38) * 1e-4;
    if (number == 1006) s.antenna_height_m = bitsU(p, 152, 16) * 1e-4;
    ++counts_["msg_" + std::to_string(number)];
    out->push_back(s);
    return;
  }
  if (number == 1019) {
    if (!need(488)) return;
    GpsEphemerisMessage m;
    GpsEphemeris& e = m.eph;
    e.prn = static_cast<int>(bitsU(p, 12, 6));
    m.week10 = static_cast<int>(bitsU(p, 18, 10));
    e.sv_accuracy_m = gpsUraMetres(static_cast<int>(bitsU(p, 28, 4)));
    e.idot_radps = bitsS(p, 34, 14) * p2(-43) * kGpsPi;
    e.iode = static_cast<double>(bitsU(p, 48, 8));
    const double toc = bitsU(p, 56, 16) * 16.0;
    e.af2_sps2 = bitsS(p, 72, 8) * p2(-55);
    e.af1_sps = bitsS(p, 80, 16) * p2(-43);
    e.af0_s = bitsS(p, 96, 22) * p2(-31);
    e.iodc = static_cast<double>(bitsU(p, 118, 10));
    e.crs_m = bitsS(p, 128, 16) * p2(-5);
    e.delta_n_radps = bitsS(p, 144, 16) * p2(-43) * kGpsPi;
    e.m0_rad = bitsS(p, 160, 32) * p2(-31) * kGpsPi;
    e.cuc_rad = bitsS(p, 192, 16) * p2(-29);
    e.e = bitsU(p, 208, 32) * p2(-33);
    e.cus_rad = bitsS(p, 240, 16) * p2(-29);
    e.sqrt_a_sqrtm = bitsU(p, 256, 32) * p2(-19);
    const double toe = bitsU(p, 288, 16) * 16.0;
    e.cic_rad = bitsS(p, 304, 16) * p2(-29);
    e.omega0_rad = bitsS(p, 320, 32) * p2(-31) * kGpsPi;
    e.cis_rad = bitsS(p, 352, 16) * p2(-29);
    e.i0_rad = bitsS(p, 368, 32) * p2(-31) * kGpsPi;
    e.crc_m = bitsS(p, 400, 16) * p2(-5);
    e.omega_rad = bitsS(p, 416, 32) * p2(-31) * kGpsPi;
    e.omega_dot_radps = bitsS(p, 448, 24) * p2(-43) * kGpsPi;
    e.tgd_s = bitsS(p, 472, 8) * p2(-31);
    e.health = static_cast<int>(bitsU(p, 480, 6));
    e.fit_interval_h = bitsU(p, 487, 1) ? 6.0 : 4.0;
    const int week = resolveGpsWeek(m.week10, reference_week_);
    e.toe = GpsTime{week, toe};
    e.toc = GpsTime{week, toc};
    if (toc - toe > kSecondsPerWeek / 2) e.toc.week -= 1;
    if (toc - toe < -kSecondsPerWeek / 2) e.toc.week += 1;
    e.transmission_tow_s = kNaN;  // not in the message
    ++counts_["msg_1019"];
    out->push_back(m);
    return;
  }
  const int group = number / 10, type = number % 10;
  const char* const* table = nullptr;
  char sys = 0;
  switch (group) {
    case 107:
      sys = 'G', table = kGps;
      break;
    case 108:
      sys = 'R', table = kGlonass;
      break;
    case 109:
      sys = 'E', table = kGalileo;
      break;
    case 110:
      sys = 'S', table = kSbas;
      break;
    case 111:
      sys = 'J', table = kQzss;
      break;
    case 112:
      sys = 'C', table = kBeidou;
      break;
    default:
      break;
  }
  if (!table || type < 4 || type > 7) {
    ++counts_["other_messages"];
    ++counts_["msg_" + std::to_string(number)];
    return;
  }
  if (!need(169)) return;
  Msm m;
  m.message = number;
  m.system = sys;
  m.type = type;
  m.station = static_cast<int>(bitsU(p, 12, 12));
  if (sys == 'R') {
    m.glonass_day = static_cast<int>(bitsU(p, 24, 3));
    m.epoch_ms = static_cast<double>(bitsU(p, 27, 27));
  } else {
    m.epoch_ms = static_cast<double>(bitsU(p, 24, 30));
  }
  m.more_follow = bitsU(p, 54, 1);
  std::vector<int> sats, sigs;
  for (int i = 0; i < 64; ++i)
    if (bitsU(p, 73 + static_cast<std::size_t>(i), 1)) sats.push_back(i + 1);
  for (int i = 0; i < 32; ++i)
    if (bitsU(p, 137 + static_cast<std::size_t>(i), 1)) sigs.push_back(i + 1);
  const std::size_t ns = sats.size(), ng = sigs.size();
  if (ns * ng > 64) {
    ++counts_["bad_cell_mask"];
    return;
  }
  std::size_t pos = 169;
  if (!need(pos + ns * ng)) return;
  std::vector<std::pair<std::size_t, std::size_t>> cells;  // (sat index, signal index)
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t g = 0; g < ng; ++g)
      if (bitsU(p, pos + s * ng + g, 1)) cells.push_back({s, g});
  pos += ns * ng;
  const bool ext = type == 5 || type == 7, hi = type == 6 || type == 7;
  const std::size_t nc = cells.size();
  const std::size_t sat_bits = ns * (ext ? 8 + 4 + 10 + 14 : 8 + 10);
  const std::size_t cell_bits =
      nc * (hi ? 20 + 24 + 10 + 1 + 10 : 15 + 22 + 4 + 1 + 6) + (ext ? nc * 15 : 0);
  if (!need(pos + sat_bits + cell_bits)) return;
  std::vector<double> rough(ns, kNaN), rate(ns, kNaN);
  std::vector<int> info(ns, 15);
  for (std::size_t s = 0; s < ns; ++s) {
    const auto ms = bitsU(p, pos + 8 * s, 8);
    if (ms != 255) rough[s] = static_cast<double>(ms);
  }
  pos += 8 * ns;
  if (ext) {
    for (std::size_t s = 0; s < ns; ++s)
      info[s] = static_cast<int>(bitsU(p, pos + 4 * s, 4));
    pos += 4 * ns;
  }
  for (std::size_t s = 0; s < ns; ++s)
    rough[s] += bitsU(p, pos + 10 * s, 10) * p2(-10);
  pos += 10 * ns;
  if (ext) {
    for (std::size_t s = 0; s < ns; ++s) {
      const auto r = bitsS(p, pos + 14 * s, 14);
      if (r != -8192) rate[s] = static_cast<double>(r);
    }
    pos += 14 * ns;
  }
  const int pr_bits = hi ? 20 : 15, cp_bits = hi ? 24 : 22, lock_bits = hi ? 10 : 4,
            cn_bits = hi ? 10 : 6;
  const std::size_t pr0 = pos, cp0 = pr0 + nc * pr_bits, lock0 = cp0 + nc * cp_bits,
                    half0 = lock0 + nc * lock_bits, cn0 = half0 + nc, rate0 = cn0 + nc * cn_bits;
  for (std::size_t c = 0; c < nc; ++c) {
    const auto [s, g] = cells[c];
    MsmSignal x;
    int prn = sats[s];
    if (sys == 'S') prn += 119;
    if (sys == 'J') prn += 192;
    x.prn = prn;
    const int id = sigs[g];
    x.code = table[id - 1];
    const int64_t fpr = bitsS(p, pr0 + c * pr_bits, pr_bits);
    const int64_t fcp = bitsS(p, cp0 + c * cp_bits, cp_bits);
    const int lock = static_cast<int>(bitsU(p, lock0 + c * lock_bits, lock_bits));
    x.half_cycle = bitsU(p, half0 + c, 1);
    const auto cn = bitsU(p, cn0 + c * cn_bits, cn_bits);
    x.cn0_dbhz = hi ? cn * 0.0625 : static_cast<double>(cn);
    x.lock_time_s = hi ? lockTime10(lock) : lockTime4(lock);
    const double r = rough[s];
    const double ms_m = kC * 1e-3;
    if (!std::isnan(r) && fpr != -(int64_t{1} << (pr_bits - 1)))
      x.pseudorange_m = (r + fpr * (hi ? p2(-29) : p2(-24))) * ms_m;
    const int k = sys == 'R' ? info[s] - 7 : 0;
    const double f = x.code.empty() ? kNaN : frequency(sys, x.code[0], k);
    if (!std::isnan(r) && fcp != -(int64_t{1} << (cp_bits - 1)) && std::isfinite(f))
      x.phase_cycles = (r + fcp * (hi ? p2(-31) : p2(-29))) * ms_m * f / kC;
    if (ext) {
      const int64_t fr = bitsS(p, rate0 + c * 15, 15);
      if (!std::isnan(rate[s]) && fr != -16384 && std::isfinite(f))
        x.doppler_hz = -(rate[s] + fr * 1e-4) * f / kC;
    }
    if (x.code.empty()) {
      ++counts_["unknown_signal"];
      continue;
    }
    m.signals.push_back(std::move(x));
  }
  ++counts_["msg_" + std::to_string(number)];
  out->push_back(std::move(m));
}

}  // namespace fusion::gnss::rtcm3
