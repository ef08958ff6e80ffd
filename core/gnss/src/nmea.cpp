#include "fusion/gnss/nmea.hpp"

#include <cmath>
#include <cstdlib>

namespace fusion::gnss::nmea {

namespace {

constexpr std::size_t kMaxLength = 256;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> f;
  std::size_t a = 0;
  for (;;) {
    const auto b = s.find(',', a);
    f.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return f;
    a = b + 1;
  }
}
// A number field: NaN when empty; false when it is not a number.
bool number(const std::string& s, double* v) {
  if (s.empty()) {
    *v = kNaN;
    return true;
  }
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*v);
}
// hhmmss.ss -> seconds of the day.
bool timeOfDay(const std::string& s, double* v) {
  double t;
  if (!number(s, &t) || s.size() < 6) return false;
  const double h = std::floor(t / 10000), m = std::floor((t - h * 10000) / 100);
  const double sec = t - h * 10000 - m * 100;
  if (h > 23 || m > 59 || sec >= 61) return false;
  *v = h * 3600 + m * 60 + sec;
  return true;
}
// (d)ddmm.mmmm and a hemisphere -> degrees.
bool angle(const std::string& value, const std::string& hemi, double limit, double* v) {
  double x;
  if (!number(value, &x)) return false;
  if (std::isnan(x)) {
    *v = kNaN;
    return true;
  }
  const double deg = std::floor(x / 100), min = x - deg * 100;
  if (min >= 60) return false;
  double d = deg + min / 60;
  if (hemi == "S" || hemi == "W")
    d = -d;
  else if (hemi != "N" && hemi != "E")
    return false;
  if (std::abs(d) > limit) return false;
  *v = d;
  return true;
}

}  // namespace

void Decoder::feed(const uint8_t* data, std::size_t size, std::vector<Sentence>* out) {
  for (std::size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '$' || c == '!') {
      if (in_) ++counts_["no_end"];  // a sentence cut by the next one
      in_ = true;
      line_.clear();
      continue;
    }
    if (!in_) continue;  // bytes between sentences (a binary protocol beside it)
    if (c == '\r' || c == '\n') {
      in_ = false;
      sentence(line_, out);
      continue;
    }
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E) {
      in_ = false;  // not text: the sentence is lost
      ++counts_["bad_character"];
      continue;
    }
    line_.push_back(c);
    if (line_.size() > kMaxLength) {
      in_ = false;
      ++counts_["too_long"];
    }
  }
}

void Decoder::sentence(const std::string& s, std::vector<Sentence>* out) {
  const auto star = s.rfind('*');
  if (star == std::string::npos || star + 3 != s.size()) {
    ++counts_["no_checksum"];
    return;
  }
  uint8_t x = 0;
  for (std::size_t i = 0; i < star; ++i)
    x = static_cast<uint8_t>(x ^ static_cast<uint8_t>(s[i]));
  char* end = nullptr;
  const std::string hex = s.substr(star + 1, 2);
  const long want = std::strtol(hex.c_str(), &end, 16);
  if (end != hex.c_str() + 2 || want != x) {
    ++counts_["checksum"];
    return;
  }
  const auto f = split(s.substr(0, star));
  if (f[0].size() < 5) {
    ++counts_["other_sentences"];
    return;
  }
  const std::string type = f[0].substr(f[0].size() - 3);
  auto bad = [&] { ++counts_["bad_field"]; };
  if (type == "GGA" && f.size() >= 14) {
    Gga g;
    double q, n;
    if (!timeOfDay(f[1], &g.utc_s) || !angle(f[2], f[3], 90, &g.lat_deg) ||
        !angle(f[4], f[5], 180, &g.lon_deg) || !number(f[6], &q) || !number(f[7], &n) ||
        !number(f[8], &g.hdop) || !number(f[9], &g.alt_msl_m) ||
        !number(f[11], &g.geoid_separation_m) || !number(f[13], &g.age_s))
      return bad();
    // Small integers, or the field is not one (a huge value would not fit an int).
    if (!(std::isnan(q) || (q >= 0 && q <= 9)) || !(std::isnan(n) || (n >= 0 && n <= 999)))
      return bad();
    g.quality = std::isnan(q) ? 0 : static_cast<int>(q);
    g.num_sats = std::isnan(n) ? 0 : static_cast<int>(n);
    ++counts_["GGA"];
    out->push_back(g);
  } else if (type == "RMC" && f.size() >= 10) {
    Rmc r;
    double knots, date;
    if (!timeOfDay(f[1], &r.utc_s) || !angle(f[3], f[4], 90, &r.lat_deg) ||
        !angle(f[5], f[6], 180, &r.lon_deg) || !number(f[7], &knots) ||
        !number(f[8], &r.course_deg) || !number(f[9], &date) || f[9].size() != 6 ||
        f[9].find_first_not_of("0123456789") != std::string::npos)
      return bad();
    r.valid = f[2] == "A";
    r.speed_mps = knots * 1852.0 / 3600.0;
    const int d = static_cast<int>(date);
    r.day = d / 10000;
    r.month = d / 100 % 100;
    r.year = 2000 + d % 100;  // NMEA's two digits: this century (1980-2079 by GPS's count)
    if (r.year >= 2080) r.year -= 100;
    if (r.day < 1 || r.day > 31 || r.month < 1 || r.month > 12) return bad();
    if (f.size() >= 13 && !f[12].empty()) r.mode = f[12][0];
    ++counts_["RMC"];
    out->push_back(r);
  } else if (type == "GST" && f.size() >= 9) {
    Gst g;
    if (!timeOfDay(f[1], &g.utc_s) || !number(f[2], &g.rms_m) || !number(f[3], &g.major_m) ||
        !number(f[4], &g.minor_m) || !number(f[5], &g.orientation_deg) ||
        !number(f[6], &g.sigma_lat_m) || !number(f[7], &g.sigma_lon_m) ||
        !number(f[8], &g.sigma_alt_m))
      return bad();
    ++counts_["GST"];
    out->push_back(g);
  } else if (type == "VTG" && f.size() >= 9) {
    Vtg v;
    double knots, kmh;
    if (!number(f[1], &v.course_deg) || !number(f[3], &v.course_magnetic_deg) ||
        !number(f[5], &knots) || !number(f[7], &kmh))
      return bad();
    v.speed_mps = !std::isnan(kmh) ? kmh / 3.6 : knots * 1852.0 / 3600.0;
    if (f.size() >= 10 && !f[9].empty()) v.mode = f[9][0];
    ++counts_["VTG"];
    out->push_back(v);
  } else {
    ++counts_["other_sentences"];
  }
}

}  // namespace fusion::gnss::nmea
