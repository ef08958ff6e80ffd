// core/gnss's NMEA 0183 decoder: the walk's receiver writes NMEA beside its UBX (the same
// solution twice): every GGA equals its NAV-PVT; sentences with a bad checksum, none, a field
// that is not a number, a latitude past 90, more than 256 characters are refused by reason, in
// any chunking, with binary bytes around them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "fusion/gnss/nmea.hpp"
#include "fusion/gnss/ubx.hpp"

using namespace fusion::gnss;

namespace {
std::string withChecksum(const std::string& body) {
  uint8_t x = 0;
  for (char c : body)
    x = static_cast<uint8_t>(x ^ static_cast<uint8_t>(c));
  char buf[8];
  std::snprintf(buf, sizeof buf, "*%02X\r\n", x);
  return "$" + body + buf;
}
std::vector<nmea::Sentence> decode(const std::string& s, std::size_t chunk, nmea::Decoder* d) {
  std::vector<nmea::Sentence> out;
  const auto* p = reinterpret_cast<const uint8_t*>(s.data());
  for (std::size_t i = 0; i < s.size(); i += chunk)
    d->feed(p + i, std::min(chunk, s.size() - i), &out);
  return out;
}
}  // namespace

TEST(Nmea, TheWalksGgaEqualsItsNavPvt) {
  std::ifstream f(std::string(FUSION_TEST_DATA_DIR) + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx",
                  std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), {});
  nmea::Decoder n;
  std::vector<nmea::Sentence> sentences;
  n.feed(bytes.data(), bytes.size(), &sentences);
  ubx::Decoder u;
  std::vector<ubx::Message> msgs;
  u.feed(bytes.data(), bytes.size(), &msgs);
  std::vector<ubx::NavPvt> pvt;
  for (const auto& m : msgs)
    if (const auto* v = std::get_if<ubx::NavPvt>(&m)) pvt.push_back(*v);
  std::vector<nmea::Gga> gga;
  for (const auto& s : sentences)
    if (const auto* g = std::get_if<nmea::Gga>(&s)) gga.push_back(*g);
  EXPECT_EQ(n.counts().at("GGA"), 536u);
  EXPECT_EQ(n.counts().at("RMC"), 536u);
  EXPECT_EQ(n.counts().at("other_sentences"), 536u + 402u);  // GLL, TXT
  EXPECT_EQ(n.counts().count("checksum"), 0u);
  ASSERT_EQ(gga.size(), pvt.size());
  for (std::size_t i = 0; i < gga.size(); ++i) {
    const auto& g = gga[i];
    const auto& p = pvt[i];
    const double utc = p.hour * 3600.0 + p.minute * 60 + p.second + p.nano_ns * 1e-9;
    EXPECT_NEAR(g.utc_s, utc, 0.006) << i;  // GGA prints hundredths
    // NAV-PVT carries 1e-7 deg (its high-precision part is NAV-HPPOSLLH), GGA 1e-7 minutes.
    EXPECT_NEAR(g.lat_deg, p.lat_deg, 5.1e-8) << i;
    EXPECT_NEAR(g.lon_deg, p.lon_deg, 5.1e-8) << i;
    EXPECT_NEAR(g.alt_msl_m, p.hmsl_m, 5e-4) << i;
    EXPECT_NEAR(g.alt_msl_m + g.geoid_separation_m, p.height_m, 1.5e-3) << i;  // two mm roundings
    EXPECT_EQ(g.quality == 4, p.carrierSolution() == 2) << i;
    EXPECT_EQ(g.quality == 5, p.carrierSolution() == 1) << i;
  }
}

TEST(Nmea, SentencesOfEveryTypeAndEveryRefusal) {
  std::string s;
  s += "\xb5\x62\x01\x07 binary noise";
  s += withChecksum("GPGGA,123519.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
  s += withChecksum("GNRMC,123519.00,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W,A");
  s += withChecksum("GPGST,123519.00,0.006,0.023,0.020,273.6,0.023,0.020,0.031");
  s += withChecksum("GPVTG,054.7,T,034.4,M,005.5,N,010.2,K,A");
  std::string bad =
      withChecksum("GPGGA,123520.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
  bad[10] = '9';  // the checksum no longer fits
  s += bad;
  s += "$GPGGA,123521.00,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,\r\n";           // none
  s += withChecksum("GPGGA,123522.00,9507.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");  // 95 N
  s += withChecksum("GPGGA,123523.00,48x7.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,");
  s += "$GP" + std::string(300, 'A') + "\r\n";
  // Found by fuzz_receivers: a satellite count that does not fit an int (and a date in exponent
  // form) are bad fields, not undefined behaviour.
  s += withChecksum("GPGGA,123525.00,4807.038,N,01131.000,E,1,8.9e100,0.9,545.4,M,46.9,M,,");
  s += withChecksum("GNRMC,123526.00,A,4807.038,N,01131.000,E,022.4,084.4,9e+300,003.1,W,A");
  s += withChecksum("GPZDA,123519.00,23,03,1994,00,00");
  s += withChecksum("GPGGA,123524.00,4807.038,S,01131.000,W,4,12,0.5,545.4,M,46.9,M,1.0,0001");
  for (std::size_t chunk : {std::size_t{1}, std::size_t{13}, s.size()}) {
    nmea::Decoder d;
    const auto out = decode(s, chunk, &d);
    ASSERT_EQ(out.size(), 5u) << chunk;
    const auto& g = std::get<nmea::Gga>(out[0]);
    EXPECT_DOUBLE_EQ(g.utc_s, 12 * 3600 + 35 * 60 + 19);
    EXPECT_NEAR(g.lat_deg, 48 + 7.038 / 60, 1e-12);
    EXPECT_NEAR(g.lon_deg, 11 + 31.0 / 60, 1e-12);
    EXPECT_EQ(g.quality, 1);
    EXPECT_EQ(g.num_sats, 8);
    EXPECT_DOUBLE_EQ(g.alt_msl_m + g.geoid_separation_m, 545.4 + 46.9);
    EXPECT_TRUE(std::isnan(g.age_s));
    const auto& r = std::get<nmea::Rmc>(out[1]);
    EXPECT_TRUE(r.valid);
    EXPECT_EQ(r.year, 1994);  // two digits, read as a year of 1980-2079
    EXPECT_NEAR(r.speed_mps, 22.4 * 1852 / 3600, 1e-12);
    EXPECT_DOUBLE_EQ(r.course_deg, 84.4);
    const auto& t = std::get<nmea::Gst>(out[2]);
    EXPECT_DOUBLE_EQ(t.sigma_lat_m, 0.023);
    EXPECT_DOUBLE_EQ(t.sigma_alt_m, 0.031);
    const auto& v = std::get<nmea::Vtg>(out[3]);
    EXPECT_NEAR(v.speed_mps, 10.2 / 3.6, 1e-12);
    EXPECT_EQ(v.mode, 'A');
    const auto& last = std::get<nmea::Gga>(out[4]);
    EXPECT_LT(last.lat_deg, 0);
    EXPECT_LT(last.lon_deg, 0);
    EXPECT_EQ(last.quality, 4);
    EXPECT_DOUBLE_EQ(last.age_s, 1.0);
    EXPECT_EQ(d.counts().at("checksum"), 1u);
    EXPECT_EQ(d.counts().at("no_checksum"), 1u);
    EXPECT_EQ(d.counts().at("bad_field"), 4u);
    EXPECT_EQ(d.counts().at("too_long"), 1u);
    EXPECT_EQ(d.counts().at("other_sentences"), 1u);
  }
}
