#include "fusion/gnss/ubx.hpp"

#include <cmath>
#include <cstring>

namespace fusion::gnss::ubx {

namespace {
uint16_t u2(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
uint32_t u4(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
int32_t i4(const uint8_t* p) {
  return static_cast<int32_t>(u4(p));
}
int16_t i2(const uint8_t* p) {
  return static_cast<int16_t>(u2(p));
}
double r8(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | p[i];
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}
float r4(const uint8_t* p) {
  const uint32_t v = u4(p);
  float f;
  std::memcpy(&f, &v, 4);
  return f;
}
}  // namespace

char systemLetter(int gnss_id) {
  switch (gnss_id) {
    case 0:
      return 'G';
    case 1:
      return 'S';
    case 2:
      return 'E';
    case 3:
      return 'C';
    case 5:
      return 'J';
    case 6:
      return 'R';
    case 7:
      return 'I';
    default:
      return '?';
  }
}

void Decoder::feed(const uint8_t* data, std::size_t size, std::vector<Message>* out) {
  fed_ += size;
  if (start_ > 0 && start_ >= buf_.size() / 2) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buf_.insert(buf_.end(), data, data + size);
  for (;;) {
    // The next sync pair.
    std::size_t i = start_;
    while (i + 1 < buf_.size() && !(buf_[i] == 0xB5 && buf_[i + 1] == 0x62))
      ++i;
    if (i > start_) counts_["garbage_bytes"] += i - start_;
    start_ = i;
    if (buf_.size() - start_ < 6) {
      if (buf_.size() - start_ == 1 && buf_[start_] != 0xB5) {  // a lone byte that starts nothing
        ++counts_["garbage_bytes"];
        ++start_;
      }
      return;
    }
    const uint8_t* h = buf_.data() + start_;
    const std::size_t len = u2(h + 4);
    if (len > max_payload_) {
      ++counts_["too_long"];
      ++counts_["garbage_bytes"];  // the sync byte: search again after it
      ++start_;
      continue;
    }
    if (buf_.size() - start_ < len + 8) return;  // wait for the rest
    uint8_t a = 0, b = 0;
    for (std::size_t k = 2; k < 6 + len; ++k) {
      a = static_cast<uint8_t>(a + h[k]);
      b = static_cast<uint8_t>(b + a);
    }
    if (a != h[6 + len] || b != h[7 + len]) {
      ++counts_["checksum"];
      ++counts_["garbage_bytes"];
      ++start_;
      continue;
    }
    frame(h[2], h[3], h + 6, len, out);
    start_ += len + 8;
  }
}

void Decoder::frame(uint8_t cls, uint8_t id, const uint8_t* p, std::size_t n,
                    std::vector<Message>* out) {
  auto need = [&](std::size_t k, const char* name) {
    if (n >= k) return true;
    ++counts_["short_payload"];
    ++counts_[std::string(name) + "_short"];
    return false;
  };
  if (cls == 0x01 && id == 0x07) {  // NAV-PVT
    if (!need(92, "NAV-PVT")) return;
    NavPvt v;
    v.itow_ms = u4(p);
    v.year = u2(p + 4);
    v.month = p[6];
    v.day = p[7];
    v.hour = p[8];
    v.minute = p[9];
    v.second = p[10];
    v.valid = p[11];
    v.t_acc_ns = u4(p + 12);
    v.nano_ns = i4(p + 16);
    v.fix_type = p[20];
    v.flags = p[21];
    v.num_sv = p[23];
    v.lon_deg = i4(p + 24) * 1e-7;
    v.lat_deg = i4(p + 28) * 1e-7;
    v.height_m = i4(p + 32) * 1e-3;
    v.hmsl_m = i4(p + 36) * 1e-3;
    v.h_acc_m = u4(p + 40) * 1e-3;
    v.v_acc_m = u4(p + 44) * 1e-3;
    v.vel_n_mps = i4(p + 48) * 1e-3;
    v.vel_e_mps = i4(p + 52) * 1e-3;
    v.vel_d_mps = i4(p + 56) * 1e-3;
    v.ground_speed_mps = i4(p + 60) * 1e-3;
    v.heading_deg = i4(p + 64) * 1e-5;
    v.speed_acc_mps = u4(p + 68) * 1e-3;
    v.heading_acc_deg = u4(p + 72) * 1e-5;
    v.pdop = u2(p + 76) * 0.01;
    ++counts_["NAV-PVT"];
    out->push_back(v);
  } else if (cls == 0x02 && id == 0x15) {  // RXM-RAWX
    if (!need(16, "RXM-RAWX")) return;
    const std::size_t m = p[11];
    if (!need(16 + 32 * m, "RXM-RAWX")) return;
    RawEpoch e;
    e.time = GpsTime{u2(p + 8), r8(p)};
    e.leap_s = static_cast<int8_t>(p[10]);
    e.rec_stat = p[12];
    for (std::size_t k = 0; k < m; ++k) {
      const uint8_t* q = p + 16 + 32 * k;
      RawMeasurement r;
      r.pseudorange_m = r8(q);
      r.carrier_phase_cycles = r8(q + 8);
      r.doppler_hz = r4(q + 16);
      r.gnss_id = q[20];
      r.sv_id = q[21];
      r.sig_id = q[22];
      r.freq_id = q[23];
      r.lock_time_s = u2(q + 24) * 1e-3;
      r.cn0_dbhz = q[26];
      r.pr_stdev = q[27] & 0x0F;
      r.cp_stdev = q[28] & 0x0F;
      r.do_stdev = q[29] & 0x0F;
      r.trk_stat = q[30];
      e.meas.push_back(r);
    }
    ++counts_["RXM-RAWX"];
    out->push_back(std::move(e));
  } else if (cls == 0x02 && id == 0x13) {  // RXM-SFRBX
    if (!need(8, "RXM-SFRBX")) return;
    NavSubframe s;
    s.gnss_id = p[0];
    s.sv_id = p[1];
    s.sig_id = p[2];
    s.freq_id = p[3];
    const std::size_t words = p[4];
    if (!need(8 + 4 * words, "RXM-SFRBX")) return;
    for (std::size_t k = 0; k < words; ++k)
      s.words.push_back(u4(p + 8 + 4 * k));
    ++counts_["RXM-SFRBX"];
    out->push_back(std::move(s));
  } else if (cls == 0x02 && id == 0x10) {  // RXM-RAW (older receivers)
    if (!need(8, "RXM-RAW")) return;
    const std::size_t m = p[6];
    if (!need(8 + 24 * m, "RXM-RAW")) return;
    RawEpoch e;
    e.old_generation = true;
    e.time = GpsTime{i2(p + 4), i4(p) * 1e-3};
    for (std::size_t k = 0; k < m; ++k) {
      const uint8_t* q = p + 8 + 24 * k;
      RawMeasurement r;
      r.carrier_phase_cycles = r8(q);
      r.pseudorange_m = r8(q + 8);
      r.doppler_hz = r4(q + 16);
      r.sv_id = q[20];
      r.gnss_id = r.sv_id >= 120 ? 1 : 0;  // PRNs 120.. are SBAS
      r.cn0_dbhz = static_cast<int8_t>(q[22]);
      r.pr_stdev = static_cast<int8_t>(q[21]);  // here: the measurement quality indicator
      r.trk_stat = static_cast<uint8_t>(1 | 2 | (q[23] ? 0 : 4));  // lli as "half cycle unknown"
      r.cp_stdev = q[23];  // the loss-of-lock indicator, kept as it was
      e.meas.push_back(r);
    }
    ++counts_["RXM-RAW"];
    out->push_back(std::move(e));
  } else if (cls == 0x02 && id == 0x11) {  // RXM-SFRB (older receivers): 24 data bits per word
    if (!need(42, "RXM-SFRB")) return;
    NavSubframe s;
    s.sv_id = p[1];
    s.gnss_id = s.sv_id >= 120 ? 1 : 0;
    s.words_have_parity = false;
    for (std::size_t k = 0; k < 10; ++k)
      s.words.push_back(u4(p + 2 + 4 * k) & 0xFFFFFFu);
    ++counts_["RXM-SFRB"];
    out->push_back(std::move(s));
  } else {
    ++counts_["other_messages"];
  }
}

}  // namespace fusion::gnss::ubx

namespace fusion::gnss::ubx {

ObsEpoch ObservationBuilder::epoch(const RawEpoch& e) {
  ObsEpoch out;
  out.time = e.time;
  std::map<int, SatObservation> sats;
  for (const auto& r : e.meas) {
    if (r.gnss_id != 0 || r.sv_id < 1 || r.sv_id > 32) {
      ++other_[systemLetter(r.gnss_id)];
      continue;
    }
    int band = 0;
    const char* code = "C1C";
    if (e.old_generation || r.sig_id == 0) {
      band = 0;
    } else if (r.sig_id == 3 || r.sig_id == 4) {
      band = 1;
      code = r.sig_id == 3 ? "C2L" : "C2S";
    } else if (r.sig_id == 6 || r.sig_id == 7) {
      band = 2;
      code = r.sig_id == 6 ? "C5I" : "C5Q";
    } else {
      ++other_['G'];
      continue;
    }
    SatObservation& s = sats[r.sv_id];
    s.prn = r.sv_id;
    Signal& g = s.band[static_cast<std::size_t>(band)];
    if (!std::isnan(g.code_m)) continue;  // L2 CL and CM both: the first one
    const bool pr = e.old_generation || r.pseudorangeValid();
    const bool cp =
        e.old_generation || (r.phaseValid() && r.carrier_phase_cycles != -0.5 && r.cp_stdev <= 5);
    g.code_m = pr ? r.pseudorange_m : kNaN;
    g.phase_cycles = cp ? r.carrier_phase_cycles : kNaN;
    g.doppler_hz = r.doppler_hz;
    g.cn0_dbhz = r.cn0_dbhz;
    g.code_type = code;
    if (!e.old_generation) {
      double& last = lock_[{r.sv_id, r.sig_id}];
      if (r.lock_time_s == 0 || r.lock_time_s < last) g.phase_lli |= 1;
      if (!(r.trk_stat & 4)) g.phase_lli |= 2;
      last = r.lock_time_s;
    } else if (r.cp_stdev) {  // RXM-RAW's loss-of-lock indicator
      g.phase_lli |= r.cp_stdev & 3;
    }
  }
  for (auto& [prn, s] : sats)
    out.sats.push_back(s);
  return out;
}

}  // namespace fusion::gnss::ubx
