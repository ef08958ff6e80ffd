#include "fusion/gnss/receiver_stream.hpp"

#include <cmath>

namespace fusion::gnss {

namespace {
// Days from 1970-01-01 to a civil date (proleptic Gregorian).
int64_t daysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}
}  // namespace

ReceiverStream::ReceiverStream(ReceiverProtocol protocol, int reference_week)
    : protocol_(protocol), reference_week_(reference_week), rtcm_(reference_week) {}

void ReceiverStream::feed(const uint8_t* data, std::size_t size, std::vector<ReceiverEvent>* out) {
  switch (protocol_) {
    case ReceiverProtocol::kUbx: {
      std::vector<ubx::Message> msgs;
      ubx_.feed(data, size, &msgs);
      for (const auto& m : msgs)
        ubxMessage(m, out);
      break;
    }
    case ReceiverProtocol::kRtcm3: {
      std::vector<rtcm3::Message> msgs;
      rtcm_.feed(data, size, &msgs);
      for (const auto& m : msgs)
        rtcmMessage(m, out);
      break;
    }
    case ReceiverProtocol::kNmea: {
      std::vector<nmea::Sentence> msgs;
      nmea_.feed(data, size, &msgs);
      for (const auto& m : msgs)
        nmeaSentence(m, out);
      break;
    }
  }
}

void ReceiverStream::finish(std::vector<ReceiverEvent>* out) {
  if (protocol_ == ReceiverProtocol::kRtcm3) flushRtcmEpoch(out);
  if (protocol_ == ReceiverProtocol::kNmea) flushNmeaEpoch(out);
}

std::map<std::string, uint64_t> ReceiverStream::counts() const {
  std::map<std::string, uint64_t> c = counts_;
  const auto& d = protocol_ == ReceiverProtocol::kUbx     ? ubx_.counts()
                  : protocol_ == ReceiverProtocol::kRtcm3 ? rtcm_.counts()
                                                          : nmea_.counts();
  for (const auto& [k, v] : d)
    c[k] += v;
  for (const auto& [k, v] : lnav_.counts())
    c[k] += v;
  for (const auto& [sys, n] : obs_.otherSystems())
    c[std::string("measurements_not_gps_") + sys] += n;
  return c;
}

void ReceiverStream::lnav(int prn, const LnavSubframe& sf, std::vector<ReceiverEvent>* out) {
  if (auto e = lnav_.add(prn, sf, week_ > 0 ? week_ : reference_week_)) {
    ReceiverEvent ev;
    ev.kind = ReceiverEvent::Kind::kEphemeris;
    ev.ephemeris = *e;
    out->push_back(ev);
  }
  if (lnav_.klobucharChanged()) {
    ReceiverEvent ev;
    ev.kind = ReceiverEvent::Kind::kKlobuchar;
    ev.klobuchar = lnav_.klobuchar();
    out->push_back(ev);
  }
}

void ReceiverStream::ubxMessage(const ubx::Message& m, std::vector<ReceiverEvent>* out) {
  if (const auto* s = std::get_if<ubx::NavSubframe>(&m)) {
    if (s->gnss_id != 0 || s->words.size() != 10 || s->sv_id < 1 || s->sv_id > 32) return;
    LnavSubframe sf;
    if (s->words_have_parity) {
      if (s->sig_id != 0) return;  // L2C, L5: CNAV, not decoded
      std::array<uint32_t, 10> w;
      std::copy(s->words.begin(), s->words.end(), w.begin());
      if (!checkLnavParity(w, &sf, nullptr)) {
        ++counts_["lnav_rejected_parity"];
        return;
      }
    } else {
      std::copy(s->words.begin(), s->words.end(), sf.begin());
    }
    lnav(s->sv_id, sf, out);
    return;
  }
  const auto* e = std::get_if<ubx::RawEpoch>(&m);
  if (!e) return;
  if (e->time.week <= 0) {
    ++counts_["epochs_without_time"];
    return;
  }
  week_ = e->time.week;
  ReceiverEvent ev;
  ev.kind = ReceiverEvent::Kind::kEpoch;
  ev.epoch = obs_.epoch(*e);
  ev.leap_seconds = (e->rec_stat & 1) ? e->leap_s : -1;
  out->push_back(std::move(ev));
}

void ReceiverStream::rtcmMessage(const rtcm3::Message& m, std::vector<ReceiverEvent>* out) {
  if (const auto* e = std::get_if<rtcm3::GpsEphemerisMessage>(&m)) {
    if (week_ <= 0) week_ = e->eph.toe.week;
    ReceiverEvent ev;
    ev.kind = ReceiverEvent::Kind::kEphemeris;
    ev.ephemeris = e->eph;
    out->push_back(ev);
    return;
  }
  const auto* x = std::get_if<rtcm3::Msm>(&m);
  if (!x || x->system != 'G') {
    if (x) counts_[std::string("msm_signals_not_gps_") + x->system] += x->signals.size();
    return;
  }
  if (rtcm_epoch_ms_ >= 0 && x->epoch_ms != rtcm_epoch_ms_) flushRtcmEpoch(out);
  rtcm_epoch_ms_ = x->epoch_ms;
  for (const auto& g : x->signals) {
    if (g.prn < 1 || g.prn > 32 || g.code.empty()) continue;
    const char band = g.code[0];
    const int b = band == '1' ? 0 : band == '2' ? 1 : band == '5' ? 2 : -1;
    if (b < 0) continue;
    SatObservation& s = rtcm_sats_[g.prn];
    s.prn = g.prn;
    Signal& sig = s.band[static_cast<std::size_t>(b)];
    if (!std::isnan(sig.code_m)) continue;  // the first signal of a band (1C before 1W)
    sig.code_m = g.pseudorange_m;
    sig.phase_cycles = g.phase_cycles;
    sig.doppler_hz = g.doppler_hz;
    sig.cn0_dbhz = g.cn0_dbhz;
    sig.code_type = "C" + g.code;
    if (g.half_cycle) sig.phase_lli |= 2;
  }
  if (!x->more_follow) flushRtcmEpoch(out);
}

void ReceiverStream::flushRtcmEpoch(std::vector<ReceiverEvent>* out) {
  if (rtcm_epoch_ms_ < 0 || rtcm_sats_.empty()) {
    rtcm_epoch_ms_ = -1;
    return;
  }
  const int week = week_ > 0 ? week_ : reference_week_;
  if (week <= 0) {
    ++counts_["epochs_without_week"];  // no 1019 yet and no reference week
  } else {
    ReceiverEvent ev;
    ev.kind = ReceiverEvent::Kind::kEpoch;
    ev.epoch.time = GpsTime{week, rtcm_epoch_ms_ * 1e-3};
    for (auto& [prn, s] : rtcm_sats_)
      ev.epoch.sats.push_back(s);
    out->push_back(std::move(ev));
  }
  rtcm_sats_.clear();
  rtcm_epoch_ms_ = -1;
}

void ReceiverStream::nmeaSentence(const nmea::Sentence& s, std::vector<ReceiverEvent>* out) {
  if (const auto* g = std::get_if<nmea::Gga>(&s)) {
    if (nmea_utc_s_ >= 0 && g->utc_s != nmea_utc_s_) flushNmeaEpoch(out);
    nmea_utc_s_ = g->utc_s;
    gga_ = *g;
  } else if (const auto* r = std::get_if<nmea::Rmc>(&s)) {
    year_ = r->year;
    month_ = r->month;
    day_ = r->day;
    if (nmea_utc_s_ >= 0 && r->utc_s != nmea_utc_s_) flushNmeaEpoch(out);
    nmea_utc_s_ = r->utc_s;
    rmc_ = *r;
  } else if (const auto* t = std::get_if<nmea::Gst>(&s)) {
    if (t->utc_s == nmea_utc_s_) gst_ = *t;
  } else if (const auto* v = std::get_if<nmea::Vtg>(&s)) {
    if (rmc_ && std::isnan(rmc_->speed_mps)) {
      rmc_->speed_mps = v->speed_mps;
      rmc_->course_deg = v->course_deg;
    }
  }
}

void ReceiverStream::flushNmeaEpoch(std::vector<ReceiverEvent>* out) {
  const bool have = gga_ && gga_->quality > 0 && std::isfinite(gga_->lat_deg);
  if (have && year_ == 0) ++counts_["fixes_without_date"];  // no RMC yet
  if (have && year_ > 0) {
    ReceiverEvent ev;
    ev.kind = ReceiverEvent::Kind::kFix;
    ReceiverFix& f = ev.fix;
    const int64_t day_ns = daysFromCivil(year_, month_, day_) * 86400 * int64_t{1'000'000'000};
    f.utc_ns = day_ns + std::llround(gga_->utc_s * 1e9);
    f.lat_deg = gga_->lat_deg;
    f.lon_deg = gga_->lon_deg;
    f.height_m =
        gga_->alt_msl_m + (std::isnan(gga_->geoid_separation_m) ? 0.0 : gga_->geoid_separation_m);
    f.quality = gga_->quality;
    f.num_sats = gga_->num_sats;
    f.hdop = gga_->hdop;
    if (rmc_ && rmc_->utc_s == gga_->utc_s && std::isfinite(rmc_->speed_mps)) {
      const double c = (std::isnan(rmc_->course_deg) ? 0.0 : rmc_->course_deg) * M_PI / 180;
      f.vel_n_mps = rmc_->speed_mps * std::cos(c);
      f.vel_e_mps = rmc_->speed_mps * std::sin(c);
    }
    if (gst_) {
      f.sigma_lat_m = gst_->sigma_lat_m;
      f.sigma_lon_m = gst_->sigma_lon_m;
      f.sigma_alt_m = gst_->sigma_alt_m;
    }
    out->push_back(ev);
  } else if (gga_ && gga_->quality == 0) {
    ++counts_["fixes_invalid"];
  }
  gga_.reset();
  gst_.reset();
  if (rmc_ && rmc_->utc_s != nmea_utc_s_) rmc_.reset();
  nmea_utc_s_ = -1;
}

}  // namespace fusion::gnss
