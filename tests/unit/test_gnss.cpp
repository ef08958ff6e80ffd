// core/gnss: RINEX reading, broadcast ephemeris, single-point positioning and RAIM, on the GEONET
// stations 0759 and 3040 (tests/data/rtklib_geonet_0759_3040, see its SOURCES.md) against
// RTKLIB's own computations, and on simulated receivers whose geometry is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "fusion/gnss/atmosphere.hpp"
#include "fusion/gnss/ephemeris.hpp"
#include "fusion/gnss/rinex.hpp"
#include "fusion/gnss/spp.hpp"
#include "fusion/nav/wgs84.hpp"

using namespace fusion::gnss;
namespace wgs84 = fusion::nav::wgs84;

namespace {

const std::string kDir = std::string(FUSION_TEST_DATA_DIR) + "/rtklib_geonet_0759_3040/";

// Precise positions (SOURCES.md): 0759 from the fixed RTK solution, 3040 RTKLIB's base position.
const Eigen::Vector3d k0759(-3976219.1875, 3382371.6043, 3652511.1414);
const Eigen::Vector3d k3040(-3978241.958, 3382840.234, 3649900.853);

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Eigen::Vector3d enuError(const Eigen::Vector3d& x, const Eigen::Vector3d& ref) {
  const auto g = wgs84::ecefToGeodetic(ref);
  const Eigen::Vector3d ned = wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad) * (x - ref);
  return {ned.y(), ned.x(), -ned.z()};
}

struct Stats {
  int n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  void add(const Eigen::Vector3d& e) {
    ++n;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  Eigen::Vector3d mean() const { return sum / n; }
  Eigen::Vector3d rms() const { return (sum2 / n).cwiseSqrt(); }
};

/// RTKLIB solution file (ECEF, epochs of GPS week 1316): whole second of the week -> position.
std::map<long, Eigen::Vector3d> readPos(const std::string& path) {
  std::map<long, Eigen::Vector3d> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream ss(line);
    std::string d, t;
    Eigen::Vector3d x;
    ss >> d >> t >> x.x() >> x.y() >> x.z();
    const GpsTime g = GpsTime::fromCalendar(std::stoi(d.substr(0, 4)), std::stoi(d.substr(5, 2)),
                                            std::stoi(d.substr(8, 2)), std::stoi(t.substr(0, 2)),
                                            std::stoi(t.substr(3, 2)), std::stod(t.substr(6)));
    out[std::lround(g.tow_s)] = x;
  }
  return out;
}

std::string epochKey(const GpsTime& t) {
  // 2005-04-02 is day 6 of GPS week 1316; the epochs are within its first hour.
  const double s = t.tow_s - 518400.0;
  const int hh = static_cast<int>(s / 3600), mm = static_cast<int>((s - hh * 3600) / 60);
  const int ss = static_cast<int>(std::lround(s - hh * 3600 - mm * 60));
  char buf[32];
  std::snprintf(buf, sizeof buf, "2005/04/02 %02d:%02d:%02d", hh, mm, ss);
  return buf;
}

struct SppRun {
  Stats ours, rtklib;
  double max_diff_m = 0;  // epoch by epoch, ours against RTKLIB's
  int only_ours = 0, only_rtklib = 0;
};

SppRun compareWithRtklib(const std::string& obs_file, const std::string& nav_file,
                         const std::string& pos_file, const Eigen::Vector3d& ref,
                         const SppConfig& cfg) {
  const RinexObs obs = readRinexObs(obs_file);
  const RinexNav nav = readRinexNav(nav_file);
  const auto rtk = readPos(pos_file);
  SppRun r;
  for (const auto& [k, x] : rtk)
    r.rtklib.add(enuError(x, ref));
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  for (const auto& e : obs.epochs) {
    const SppSolution s = solveSpp(e, nav, cfg, seed);
    const auto it = rtk.find(std::lround(e.time.tow_s));
    if (!s.valid) {
      if (it != rtk.end()) ++r.only_rtklib;
      continue;
    }
    seed = s.position_ecef_m;
    r.ours.add(enuError(s.position_ecef_m, ref));
    if (it == rtk.end()) {
      ++r.only_ours;
      continue;
    }
    r.max_diff_m = std::max(r.max_diff_m, (s.position_ecef_m - it->second).norm());
  }
  return r;
}

void report(const char* what, const SppRun& r) {
  std::printf(
      "%s: %d epochs (RTKLIB %d)\n  ours   mean ENU (%+.2f, %+.2f, %+.2f) RMS (%.2f, %.2f, %.2f) "
      "m\n"
      "  RTKLIB mean ENU (%+.2f, %+.2f, %+.2f) RMS (%.2f, %.2f, %.2f) m; largest epoch "
      "difference %.3f m\n",
      what, r.ours.n, r.rtklib.n, r.ours.mean().x(), r.ours.mean().y(), r.ours.mean().z(),
      r.ours.rms().x(), r.ours.rms().y(), r.ours.rms().z(), r.rtklib.mean().x(),
      r.rtklib.mean().y(), r.rtklib.mean().z(), r.rtklib.rms().x(), r.rtklib.rms().y(),
      r.rtklib.rms().z(), r.max_diff_m);
}

}  // namespace

// ---- RINEX --------------------------------------------------------------------------------------

TEST(Rinex, ReadsTheGeonetObservationAndNavigationFiles) {
  const RinexObs obs = readRinexObs(kDir + "07590920.05o");
  EXPECT_DOUBLE_EQ(obs.header.version, 2.10);
  EXPECT_EQ(obs.header.marker_name, "0759");
  EXPECT_EQ(obs.header.receiver_type, "TRIMBLE 5700");
  EXPECT_DOUBLE_EQ(obs.header.approx_position_ecef_m[0], -3976219.5082);
  EXPECT_DOUBLE_EQ(obs.header.interval_s, 30.0);
  ASSERT_EQ(obs.header.gps_observables, (std::vector<std::string>{"L1", "C1", "L2", "P2"}));
  ASSERT_EQ(obs.epochs.size(), 120u);
  const ObsEpoch& e0 = obs.epochs.front();
  EXPECT_EQ(e0.time.week, 1316);
  EXPECT_DOUBLE_EQ(e0.time.tow_s, 518400.0);
  ASSERT_EQ(e0.sats.size(), 8u);
  EXPECT_EQ(e0.sats[0].prn, 3);
  EXPECT_DOUBLE_EQ(e0.sats[0].l1().code_m, 24767686.375);
  EXPECT_DOUBLE_EQ(e0.sats[0].l1().phase_cycles, 55923622.160);
  EXPECT_DOUBLE_EQ(e0.sats[0].l2().code_m, 24767684.822);
  EXPECT_EQ(e0.sats[0].l2().code_type, "P2");
  EXPECT_TRUE(std::isnan(e0.sats[0].l1().doppler_hz));
  // The receiver steers its clock in steps: epochs sit milliseconds off the 30-s grid.
  EXPECT_NEAR(obs.epochs[40].time.tow_s, 518400.0 + 1200.001, 1e-9);
  EXPECT_TRUE(obs.skipped.observables.empty());

  const RinexNav nav = readRinexNav(kDir + "07590920.05n");
  EXPECT_TRUE(nav.klobuchar.valid);
  EXPECT_DOUBLE_EQ(nav.klobuchar.alpha[0], 1.1180e-08);
  EXPECT_DOUBLE_EQ(nav.klobuchar.beta[3], -1.3110e+05);
  ASSERT_TRUE(nav.leap_seconds.has_value());
  EXPECT_EQ(*nav.leap_seconds, 13);
  ASSERT_FALSE(nav.gps.empty());
  const GpsEphemeris& g1 = nav.gps.front();
  EXPECT_EQ(g1.prn, 1);
  EXPECT_DOUBLE_EQ(g1.af0_s, 3.966595977540e-04);
  EXPECT_DOUBLE_EQ(g1.sqrt_a_sqrtm, 5.153636478420e+03);
  EXPECT_DOUBLE_EQ(g1.toe.tow_s, 525600.0);
  EXPECT_EQ(g1.toe.week, 1316);
  EXPECT_DOUBLE_EQ(g1.tgd_s, -3.259629011150e-09);
  EXPECT_DOUBLE_EQ(g1.iodc, 396.0);
}

TEST(Rinex, Version3FilesGiveTheSameObservationsEphemeridesAndSolutions) {
  const RinexObs o2 = readRinexObs(kDir + "07590920.05o");
  const RinexObs o3 = readRinexObs(kDir + "0759_rinex303.obs");
  const RinexNav n2 = readRinexNav(kDir + "07590920.05n");
  const RinexNav n3 = readRinexNav(kDir + "0759_rinex303.nav");
  EXPECT_DOUBLE_EQ(o3.header.version, 3.03);
  EXPECT_EQ(o3.header.gps_observables, (std::vector<std::string>{"C1C", "L1C", "C2W", "L2W"}));
  ASSERT_EQ(o3.epochs.size(), o2.epochs.size());
  for (std::size_t k = 0; k < o2.epochs.size(); ++k) {
    ASSERT_EQ(o3.epochs[k].sats.size(), o2.epochs[k].sats.size());
    EXPECT_DOUBLE_EQ(o3.epochs[k].time.minus(o2.epochs[k].time), 0.0);
    for (std::size_t s = 0; s < o2.epochs[k].sats.size(); ++s) {
      const auto &a = o2.epochs[k].sats[s], &b = o3.epochs[k].sats[s];
      EXPECT_EQ(a.prn, b.prn);
      const auto same = [](double x, double y) {
        return (std::isnan(x) && std::isnan(y)) || x == y;
      };
      EXPECT_TRUE(same(a.l1().code_m, b.l1().code_m));
      EXPECT_TRUE(same(a.l2().code_m, b.l2().code_m));
      EXPECT_TRUE(same(a.l1().phase_cycles, b.l1().phase_cycles));
    }
  }
  ASSERT_EQ(n3.gps.size(), n2.gps.size());
  EXPECT_EQ(n3.leap_seconds, n2.leap_seconds);
  EXPECT_EQ(n3.klobuchar.alpha, n2.klobuchar.alpha);
  for (std::size_t k = 0; k < n2.gps.size(); ++k) {
    EXPECT_EQ(n3.gps[k].prn, n2.gps[k].prn);
    EXPECT_DOUBLE_EQ(n3.gps[k].toe.minus(n2.gps[k].toe), 0.0);
    EXPECT_DOUBLE_EQ(n3.gps[k].m0_rad, n2.gps[k].m0_rad);
    EXPECT_DOUBLE_EQ(n3.gps[k].fit_interval_h, n2.gps[k].fit_interval_h);
  }
  const SppSolution s2 = solveSpp(o2.epochs[7], n2, SppConfig{});
  const SppSolution s3 = solveSpp(o3.epochs[7], n3, SppConfig{});
  ASSERT_TRUE(s2.valid && s3.valid);
  EXPECT_LT((s2.position_ecef_m - s3.position_ecef_m).norm(), 1e-6);
}

TEST(Rinex, AMalformedFieldNamesFileLineAndColumn) {
  std::string text = slurp(kDir + "07590920.05o");
  // Line 19 is G03's record of the first epoch; put a letter into its C1 value (columns 17-30).
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
    lines.push_back(l);
  ASSERT_GT(lines.size(), 20u);
  lines[18].replace(20, 1, "x");
  std::string broken;
  for (const auto& l : lines)
    broken += l + "\n";
  try {
    parseRinexObs(broken, "0759.o");
    FAIL() << "a malformed value was accepted";
  } catch (const RinexError& e) {
    EXPECT_NE(std::string(e.what()).find("0759.o:19:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("observation value"), std::string::npos) << e.what();
  }
  // A truncated record, a missing END OF HEADER, a navigation file given as observations.
  EXPECT_THROW(parseRinexObs(text.substr(0, text.size() - 200), "cut.o"), RinexError);
  try {
    parseRinexObs(text.substr(0, 1000), "head.o");
    FAIL();
  } catch (const RinexError& e) {
    EXPECT_NE(std::string(e.what()).find("END OF HEADER"), std::string::npos) << e.what();
  }
  try {
    parseRinexObs(slurp(kDir + "07590920.05n"), "nav.n");
    FAIL();
  } catch (const RinexError& e) {
    EXPECT_NE(std::string(e.what()).find("nav.n:1:21: file type 'N'"), std::string::npos)
        << e.what();
  }
  std::string nav = slurp(kDir + "07590920.05n");
  const auto p = nav.find("5.153636478420D+03");
  ASSERT_NE(p, std::string::npos);
  nav.replace(p + 3, 1, "?");
  try {
    parseRinexNav(nav, "bad.n");
    FAIL();
  } catch (const RinexError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.n:15:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sqrt(A)"), std::string::npos) << e.what();
  }
}

TEST(Rinex, UnknownObservablesOtherSystemsAndEventsAreSkippedAndCounted) {
  auto hdr = [](const std::string& body, const std::string& label) {
    std::string l = body;
    l.resize(60, ' ');
    return l + label + "\n";
  };
  std::string t;
  t += hdr("     3.03           OBSERVATION DATA    M: Mixed", "RINEX VERSION / TYPE");
  t += hdr("G    5 C1C L1C C6I S1C D1C", "SYS / # / OBS TYPES");
  t += hdr("R    2 C1C L1C", "SYS / # / OBS TYPES");
  t += hdr("", "END OF HEADER");
  t += "> 2020 01 05 10 00 00.0000000  0  2\n";
  t += "G05  21000000.123   110354000.12345        12.000          45.000       -1234.567\n";
  t += "R07  20000000.000   100000000.000\n";
  t += "> 2020 01 05 10 00 01.0000000  4  1\n";
  t += hdr("a comment inside the data", "COMMENT");
  t += "> 2020 01 05 10 00 02.0000000  0  1\n";
  t += "G05  21000000.456   110354001.12345                        44.000\n";
  const RinexObs o = parseRinexObs(t, "mixed.obs");
  ASSERT_EQ(o.epochs.size(), 2u);
  EXPECT_EQ(o.skipped.event_records, 1u);
  EXPECT_EQ(o.skipped.other_system_satellites, 1u);
  ASSERT_EQ(o.skipped.observables.count("C6I"), 1u);
  EXPECT_EQ(o.skipped.observables.at("C6I"), 1u);  // blank in the second epoch: nothing dropped
  ASSERT_EQ(o.epochs[0].sats.size(), 1u);
  const SatObservation& s = o.epochs[0].sats[0];
  EXPECT_EQ(s.prn, 5);
  EXPECT_DOUBLE_EQ(s.l1().code_m, 21000000.123);
  EXPECT_DOUBLE_EQ(s.l1().phase_cycles, 110354000.123);
  EXPECT_EQ(s.l1().phase_lli, 4);
  EXPECT_DOUBLE_EQ(s.l1().cn0_dbhz, 45.0);
  EXPECT_DOUBLE_EQ(s.l1().doppler_hz, -1234.567);
  EXPECT_DOUBLE_EQ(o.epochs[1].time.minus(o.epochs[0].time), 2.0);
  EXPECT_DOUBLE_EQ(o.epochs[1].sats[0].l1().cn0_dbhz, 44.0);
}

TEST(Rinex, AMixedVersion3NavigationFileKeepsGpsAndCountsTheOthers) {
  // The GPS records of the converted 0759 file, with a GLONASS (4 lines) and a Galileo (8 lines)
  // record between them.
  const std::string gps = slurp(kDir + "0759_rinex303.nav");
  const auto end = gps.find("END OF HEADER");
  ASSERT_NE(end, std::string::npos);
  const auto body = gps.find('\n', end) + 1;
  std::string glonass =
      "R05 2005 04 02 00 15 00 1.234567890123D-05 0.000000000000D+00 5.184000000000D+05\n";
  for (int k = 0; k < 3; ++k)
    glonass += "     1.000000000000D+04 1.000000000000D+00 0.000000000000D+00 0.000000000000D+00\n";
  std::string galileo =
      "E11 2005 04 02 00 10 00 1.234567890123D-05 0.000000000000D+00 0.000000000000D+00\n";
  for (int k = 0; k < 7; ++k)
    galileo += "     1.000000000000D+00 1.000000000000D+00 0.000000000000D+00 0.000000000000D+00\n";
  std::size_t first_end = body;  // after the first GPS record's 8 lines
  for (int k = 0; k < 8; ++k)
    first_end = gps.find('\n', first_end) + 1;
  const std::string mixed = gps.substr(0, body) + glonass + gps.substr(body, first_end - body) +
                            galileo + gps.substr(first_end);
  const RinexNav a = parseRinexNav(gps, "gps.nav");
  const RinexNav b = parseRinexNav(mixed, "mixed.nav");
  EXPECT_EQ(b.other_system_records, 2u);
  ASSERT_EQ(b.gps.size(), a.gps.size());
  for (std::size_t k = 0; k < a.gps.size(); ++k) {
    EXPECT_EQ(b.gps[k].prn, a.gps[k].prn);
    EXPECT_DOUBLE_EQ(b.gps[k].m0_rad, a.gps[k].m0_rad);
  }
}

// Hostile input: random byte mutations, truncations and line duplications of the real files.
// Each either parses or throws RinexError naming a place in the file; none crashes, hangs or
// throws anything else, and a parsed file's epochs keep their order of lines.
TEST(Rinex, MutatedFilesParseOrFailWithAPlaceNeverCrash) {
  const std::string obs = slurp(kDir + "07590920.05o");
  const std::string nav = slurp(kDir + "07590920.05n");
  std::mt19937_64 rng(13);
  const std::string junk = " 0123456789.-+DEe\n\r\t>GRxyz\x01\xff";
  int parsed = 0, refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const bool is_obs = trial % 2 == 0;
    std::string t = is_obs ? obs : nav;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 4) {
        case 0:
          t[at] = junk[rng() % junk.size()];
          break;  // a byte
        case 1:
          t.erase(at, std::min<std::size_t>(1 + rng() % 200, t.size() - at));
          break;
        case 2:
          t.insert(at, t.substr(at, std::min<std::size_t>(rng() % 300, t.size() - at)));
          break;
        case 3:
          t.resize(at);
          break;  // truncated
      }
      if (t.empty()) t = "x";
    }
    try {
      if (is_obs) {
        const RinexObs o = parseRinexObs(t, "m.o");
        for (std::size_t e = 1; e < o.epochs.size(); ++e)
          EXPECT_GT(o.epochs[e].line, o.epochs[e - 1].line);
      } else {
        parseRinexNav(t, "m.n");
      }
      ++parsed;
    } catch (const RinexError& e) {
      const std::string w = e.what();
      EXPECT_TRUE(w.rfind(is_obs ? "m.o:" : "m.n:", 0) == 0) << w;
      ++refused;
    }
  }
  std::printf("400 mutated RINEX files: %d parsed, %d refused with file:line:column\n", parsed,
              refused);
  EXPECT_GT(refused, 100);
}

// ---- broadcast ephemeris ------------------------------------------------------------------------

TEST(Ephemeris, SatellitePositionsAndClocksMatchRtklibToAMillimetre) {
  const RinexObs obs = readRinexObs(kDir + "07590920.05o");
  const RinexNav nav = readRinexNav(kDir + "07590920.05n");
  std::ifstream in(kDir + "rtklib_satpos_0759.csv");
  std::string line;
  int compared = 0;
  double worst_m = 0, worst_ns = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("epoch", 0) == 0) continue;
    std::istringstream ss(line);
    std::string epoch, f;
    std::getline(ss, epoch, ',');
    std::vector<double> v;
    while (std::getline(ss, f, ','))
      v.push_back(std::stod(f));
    ASSERT_EQ(v.size(), 5u) << line;
    const int prn = static_cast<int>(v[0]);
    const ObsEpoch* e = nullptr;
    for (const auto& c : obs.epochs)
      if (epochKey(c.time) == epoch.substr(0, 19)) e = &c;
    ASSERT_NE(e, nullptr) << epoch;
    const SatObservation* so = nullptr;
    for (const auto& s : e->sats)
      if (s.prn == prn) so = &s;
    ASSERT_NE(so, nullptr) << line;
    // Transmission time as RTKLIB forms it: reception minus code travel minus satellite clock.
    const GpsEphemeris* eph = selectGpsEphemeris(nav, prn, e->time);
    ASSERT_NE(eph, nullptr);
    GpsTime tx = e->time.plus(-so->l1().code_m / kSpeedOfLight_mps);
    tx = tx.plus(-gpsSatelliteClock(*eph, tx));
    const SatelliteState st = gpsSatelliteState(*eph, tx);
    const double d = (st.position_ecef_m - Eigen::Vector3d(v[1], v[2], v[3])).norm();
    const double dns = std::abs(st.clock_bias_s * 1e9 - v[4]);
    worst_m = std::max(worst_m, d);
    worst_ns = std::max(worst_ns, dns);
    EXPECT_LT(d, 1e-3) << line;
    EXPECT_LT(dns, 2e-3) << line;  // RTKLIB prints 1 ps
    ++compared;
  }
  std::printf("%d satellite states against RTKLIB: worst position %.2f mm, worst clock %.4f ns\n",
              compared, worst_m * 1e3, worst_ns);
  EXPECT_GE(compared, 50);
}

TEST(Ephemeris, UraStandsForTheNominalValueOfItsIndex) {
  EXPECT_DOUBLE_EQ(userRangeAccuracy_m(0.0), 2.4);
  EXPECT_DOUBLE_EQ(userRangeAccuracy_m(1.0), 2.4);
  EXPECT_DOUBLE_EQ(userRangeAccuracy_m(2.8), 3.4);
  EXPECT_DOUBLE_EQ(userRangeAccuracy_m(10.0), 13.65);
  EXPECT_DOUBLE_EQ(userRangeAccuracy_m(-1.0), 6144.0);
}

// ---- single-point positioning -------------------------------------------------------------------

TEST(Spp, GeonetStationsAreNoWorseThanRtklibOnEveryAxis) {
  const SppConfig cfg;  // broadcast Klobuchar, Saastamoinen, 15 deg mask: RTKLIB's brdc+saas
  const SppRun a = compareWithRtklib(kDir + "07590920.05o", kDir + "07590920.05n",
                                     kDir + "spp_0759_ecef_iono_tropo.pos", k0759, cfg);
  const SppRun b = compareWithRtklib(kDir + "30400920.05o", kDir + "30400920.05n",
                                     kDir + "spp_3040_ecef_iono_tropo.pos", k3040, cfg);
  report("0759 Klobuchar + Saastamoinen", a);
  report("3040 Klobuchar + Saastamoinen", b);
  for (const SppRun* r : {&a, &b}) {
    EXPECT_EQ(r->ours.n, r->rtklib.n);
    EXPECT_EQ(r->only_ours + r->only_rtklib, 0);
    EXPECT_LT(r->max_diff_m, 0.01);
    for (int k = 0; k < 3; ++k)
      EXPECT_LE(r->ours.rms()(k), r->rtklib.rms()(k) + 0.005);
  }
  SppConfig dual;
  dual.ionosphere = IonosphereModel::kDualFrequency;
  const SppRun c = compareWithRtklib(kDir + "07590920.05o", kDir + "07590920.05n",
                                     kDir + "spp_0759_ecef_dual_freq.pos", k0759, dual);
  report("0759 dual-frequency (C1/P2) + Saastamoinen", c);
  EXPECT_EQ(c.ours.n, c.rtklib.n);
  EXPECT_LT(c.max_diff_m, 0.05);
  for (int k = 0; k < 3; ++k)
    EXPECT_LE(c.ours.rms()(k), c.rtklib.rms()(k) + 0.005);
}

TEST(Spp, RaimExcludesAFiftyMetreErrorOnOneSatellite) {
  const RinexObs obs = readRinexObs(kDir + "07590920.05o");
  const RinexNav nav = readRinexNav(kDir + "07590920.05n");
  const SppConfig cfg;
  constexpr double kBias_m = 50.0;
  int clean_alarms = 0, detectable = 0, excluded_right = 0, excluded_wrong = 0, failed = 0;
  int hidden = 0, hidden_passed = 0, five_sat_epochs = 0, five_sat_flagged = 0;
  for (std::size_t k = 0; k < obs.epochs.size(); ++k) {
    const ObsEpoch& e = obs.epochs[k];
    const SppSolution clean = solveSpp(e, nav, cfg, k0759);
    if (!clean.valid) continue;
    if (clean.raim != RaimResult::kPassed) ++clean_alarms;
    std::vector<const SppSatellite*> used;
    for (const auto& s : clean.satellites)
      if (s.use == SatelliteUse::kUsed) used.push_back(&s);
    if (used.size() < 6) continue;  // exclusion needs 2 redundant satellites
    // The error on every used satellite in turn.
    for (const SppSatellite* victim : used) {
      ObsEpoch bad = e;
      for (auto& s : bad.sats)
        if (s.prn == victim->prn) s.band[0].code_m += kBias_m;
      const SppSolution r = solveSpp(bad, nav, cfg, k0759);
      EXPECT_NE(r.raim, RaimResult::kOff);
      if (victim->minimal_detectable_bias_m > kBias_m) {
        // The geometry hides an error of this size on this satellite (a low one that no other
        // satellite checks): the solution says so through the bound.
        ++hidden;
        if (r.raim == RaimResult::kPassed) ++hidden_passed;
        continue;
      }
      ++detectable;
      if (r.raim == RaimResult::kExcluded && r.excluded_prn == victim->prn) {
        ++excluded_right;
        EXPECT_TRUE(r.valid);
        EXPECT_LT((r.position_ecef_m - clean.position_ecef_m).norm(), 20.0);
      } else if (r.raim == RaimResult::kExcluded) {
        ++excluded_wrong;
      } else {
        EXPECT_EQ(r.raim, RaimResult::kFailed)
            << "a detectable 50 m error on G" << victim->prn << " passed at epoch " << k;
        EXPECT_FALSE(r.valid);
        ++failed;
      }
    }
    // With 5 satellites the error is detected but cannot be told apart: no solution, and why.
    const SppSatellite* victim = used[k % used.size()];
    ObsEpoch five;
    five.time = e.time;
    int others = 0;
    for (const auto& s : e.sats) {
      bool is_used = false;
      for (const auto* u : used)
        is_used = is_used || u->prn == s.prn;
      if (!is_used || (s.prn != victim->prn && others == 4)) continue;
      five.sats.push_back(s);
      if (s.prn == victim->prn)
        five.sats.back().band[0].code_m += kBias_m;
      else
        ++others;
    }
    const SppSolution f = solveSpp(five, nav, cfg, k0759);
    if (f.satellites_used == 5 && f.chi_square_threshold > 0 && f.raim != RaimResult::kPassed) {
      ++five_sat_epochs;
      if (f.raim == RaimResult::kFailed && !f.valid && f.problem.find("RAIM") != std::string::npos)
        ++five_sat_flagged;
    }
  }
  std::printf(
      "RAIM, %.0f m on one satellite (each used satellite of every epoch with >= 6):\n"
      "  detectable by the geometry %d: excluded the right one %d, a wrong one %d, no "
      "solution %d\n  hidden by the geometry (bound > %.0f m) %d, of which passed %d\n"
      "  false alarms without the error %d; detected on 5 satellites: no solution %d of %d\n",
      kBias_m, detectable, excluded_right, excluded_wrong, failed, kBias_m, hidden, hidden_passed,
      clean_alarms, five_sat_flagged, five_sat_epochs);
  EXPECT_GT(detectable, 400);
  // A fault is excluded when the residuals identify it; when two satellites explain them almost
  // equally well, no solution (and why) rather than a guess that may keep the fault.
  EXPECT_GE(excluded_right, detectable * 80 / 100);
  EXPECT_EQ(excluded_wrong, 0);
  EXPECT_EQ(clean_alarms, 0);
  EXPECT_GT(five_sat_epochs, 50);
  EXPECT_EQ(five_sat_flagged, five_sat_epochs);
}

TEST(Spp, TooFewSatellitesIsNoSolutionAndSaysWhy) {
  const RinexObs obs = readRinexObs(kDir + "07590920.05o");
  const RinexNav nav = readRinexNav(kDir + "07590920.05n");
  ObsEpoch e = obs.epochs[0];
  e.sats.resize(3);
  const SppSolution s = solveSpp(e, nav, SppConfig{}, k0759);
  EXPECT_FALSE(s.valid);
  EXPECT_NE(s.problem.find("satellites usable, 4 needed"), std::string::npos) << s.problem;
  RinexNav empty;
  const SppSolution n = solveSpp(obs.epochs[0], empty, SppConfig{}, k0759);
  EXPECT_FALSE(n.valid);
  for (const auto& sat : n.satellites)
    EXPECT_EQ(sat.use, SatelliteUse::kNoEphemeris);
}

namespace {

/// Exact pseudorange and Doppler of a receiver at r (ECEF, moving at v) at GPS time t, with
/// receiver clock bias b (s) and drift d (s/s): the light-time equation solved in the frame of
/// reception, and the range rate by differentiating it numerically (independent of the solver's
/// line-of-sight model).
struct Synth {
  double pseudorange_m, doppler_hz;
};

double lightTimeRange(const GpsEphemeris& eph, const Eigen::Vector3d& r, const GpsTime& t_rx,
                      double* sat_clock_s) {
  double tau = 0.075;
  for (int it = 0; it < 20; ++it) {
    const GpsTime tx = t_rx.plus(-tau);
    const Eigen::Vector3d rs = gpsSatelliteState(eph, tx).position_ecef_m;
    const double a = kGpsEarthRate_radps * tau;
    const Eigen::Vector3d rr(std::cos(a) * rs.x() + std::sin(a) * rs.y(),
                             -std::sin(a) * rs.x() + std::cos(a) * rs.y(), rs.z());
    tau = (rr - r).norm() / kSpeedOfLight_mps;
  }
  *sat_clock_s = gpsSatelliteClock(eph, t_rx.plus(-tau));
  return tau * kSpeedOfLight_mps;
}

Synth synthesize(const GpsEphemeris& eph, const Eigen::Vector3d& r, const Eigen::Vector3d& v,
                 const GpsTime& t, double b, double d) {
  double dts = 0, dts1 = 0, dts0 = 0;
  const double rho = lightTimeRange(eph, r, t, &dts);
  constexpr double h = 0.01;
  const double rho1 = lightTimeRange(eph, r + v * h, t.plus(h), &dts1);
  const double rho0 = lightTimeRange(eph, r - v * h, t.plus(-h), &dts0);
  const double rate = (rho1 - rho0) / (2 * h) + kSpeedOfLight_mps * (d - (dts1 - dts0) / (2 * h));
  return {rho + kSpeedOfLight_mps * (b - dts + eph.tgd_s), -rate * kL1Hz / kSpeedOfLight_mps};
}

}  // namespace

TEST(Spp, SimulatedMovingReceiverIsRecoveredExactlyWithDopplerVelocity) {
  const RinexNav nav = readRinexNav(kDir + "07590920.05n");
  const RinexObs real = readRinexObs(kDir + "07590920.05o");
  const Eigen::Vector3d r = k0759 + Eigen::Vector3d(120.0, -40.0, 75.0);
  const auto g = wgs84::ecefToGeodetic(r);
  const Eigen::Matrix3d C_en = wgs84::nedFromEcefRotation(g.lat_rad, g.lon_rad).transpose();
  const Eigen::Vector3d v_ned(14.0, -9.0, 0.4);
  const Eigen::Vector3d v = C_en * v_ned;
  const double b = 3.1e-4, d = 2.0e-8;  // receiver clock: 93 km, 6 m/s
  SppConfig cfg;
  cfg.ionosphere = IonosphereModel::kNone;
  cfg.troposphere = TroposphereModel::kNone;
  int epochs = 0;
  for (std::size_t k = 0; k < 110; k += 17) {  // the last epochs' geometry is poor (GDOP > 30)
    const GpsTime t = real.epochs[k].time;     // true reception time (GPST)
    ObsEpoch e;
    e.time = t.plus(b);  // the receiver stamps with its own clock
    for (const auto& so : real.epochs[k].sats) {
      const GpsEphemeris* eph = selectGpsEphemeris(nav, so.prn, t);
      ASSERT_NE(eph, nullptr);
      const Synth s = synthesize(*eph, r, v, t, b, d);
      SatObservation o;
      o.prn = so.prn;
      o.band[0].code_m = s.pseudorange_m;
      o.band[0].doppler_hz = s.doppler_hz;
      e.sats.push_back(o);
    }
    const SppSolution sol = solveSpp(e, nav, cfg);
    ASSERT_TRUE(sol.valid) << sol.problem;
    EXPECT_LT((sol.position_ecef_m - r).norm(), 2e-3) << "epoch " << k;
    EXPECT_NEAR(sol.clock_bias_m, b * kSpeedOfLight_mps, 2e-3);
    EXPECT_LT(sol.chi_square, 1e-6);
    ASSERT_TRUE(sol.velocity_valid);
    EXPECT_LT((sol.velocityNed() - v_ned).norm(), 2e-3) << "epoch " << k;
    EXPECT_NEAR(sol.clock_drift_mps, d * kSpeedOfLight_mps, 2e-3);
    EXPECT_GT(sol.dops.pdop, sol.dops.hdop);
    EXPECT_GT(sol.dops.gdop, sol.dops.pdop);
    ++epochs;
  }
  EXPECT_GE(epochs, 7);
}

TEST(Atmosphere, SaastamoinenAndKlobucharBehaveAsTheirModels) {
  // Zenith delay at sea level of the standard atmosphere: about 2.3 m dry + 0.1-0.2 m wet.
  const double z = saastamoinenDelay_m(0.6, 0.0, kGpsPi / 2);
  EXPECT_GT(z, 2.3);
  EXPECT_LT(z, 2.6);
  EXPECT_NEAR(saastamoinenDelay_m(0.6, 0.0, kGpsPi / 6), z * 2.0, 0.05);  // 1/sin(30 deg)
  EXPECT_EQ(saastamoinenDelay_m(0.6, 0.0, -0.1), 0.0);
  KlobucharCoefficients k;
  k.valid = true;
  k.alpha = {1.118e-8, 1.49e-8, -5.96e-8, -5.96e-8};
  k.beta = {8.806e4, 1.638e4, -1.966e5, -1.311e5};
  // Night floor: 5 ns times the slant factor; afternoon: larger.
  const LookAngles zenith{kGpsPi / 2, 0};
  // Local time at the pierce point is GPST + longitude * 12 h / 180 deg (9.3 h at 139.6 deg E).
  const GpsTime night{1316, 518400.0 + (3.0 + 24.0 - 9.307) * 3600};  // about 03:00 local
  const GpsTime noon{1316, 518400.0 + (14.0 - 9.307) * 3600};         // about 14:00 local
  EXPECT_NEAR(klobucharL1Delay_m(k, night, 0.6137, 2.4367, zenith), 5e-9 * kSpeedOfLight_mps, 0.3);
  EXPECT_GT(klobucharL1Delay_m(k, noon, 0.6137, 2.4367, zenith), 2.5);
}

TEST(GpsTime, CalendarWeekAndUtc) {
  const GpsTime t = GpsTime::fromCalendar(2005, 4, 2, 0, 20, 0.001);
  EXPECT_EQ(t.week, 1316);
  EXPECT_NEAR(t.tow_s, 519600.001, 1e-9);
  // 2005-04-02 00:00:00 GPST = 2005-04-01 23:59:47 UTC = 1112399987 s since 1970.
  EXPECT_EQ(GpsTime::fromCalendar(2005, 4, 2, 0, 0, 0).unixUtcNs(13), 1112399987LL * 1000000000);
  const GpsTime back = gpsTimeFromUnixUtcNs(t.unixUtcNs(13), 13);
  EXPECT_EQ(back.week, t.week);
  EXPECT_NEAR(back.tow_s, t.tow_s, 1e-9);
  EXPECT_EQ(t.plus(-519600.002).week, 1315);
}
