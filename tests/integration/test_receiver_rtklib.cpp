// The u-blox decoder against RTKLIB (Debian's `rtklib` package, run here on the same files):
// every observation convbin writes to RINEX (each signal's pseudorange, carrier phase, Doppler
// and C/N0, per epoch, every system) equals the decoded value to the precision RINEX prints,
// and every GPS ephemeris of its navigation file equals the one assembled from the subframes.
// For the walk's modern receiver (RXM-RAWX, RXM-SFRBX) and RTKLIB's own older log (RXM-RAW,
// RXM-SFRB). The walk's NAV-PVT equals its reference .pos file (made from those messages).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "fusion/gnss/receiver_stream.hpp"
#include "fusion/gnss/rinex.hpp"
#include "fusion/gnss/rtcm3.hpp"
#include "fusion/gnss/ubx.hpp"
#include "launch_to_end.hpp"
#include "test_domain.hpp"

using namespace fusion::gnss;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(FUSION_SOURCE_DIR) + "/tests/data";

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), {});
}
std::string readText(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

// convbin on `input`: RINEX 3 observations (with Doppler and C/N0) and navigation, in a fresh
// folder. Fails the test when RTKLIB is missing: the comparison is the point.
fs::path convbin(const std::string& input, const std::string& name,
                 const std::string& format = "ubx", const std::string& extra = "") {
  const fs::path dir =
      fs::temp_directory_path() / ("fusion-convbin-" + name + "-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cmd = "convbin -r " + format + " " + extra + " -od -os -o " +
                          (dir / "x.obs").string() + " -n " + (dir / "x.nav").string() + " " +
                          input + " >" + (dir / "convbin.log").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0)
      << "convbin failed or is missing (Debian package rtklib): " << cmd;
  return dir;
}

// A RINEX 3 observation file, every system: (epoch tow, "G10", "C1C") -> value.
struct Obs {
  std::map<std::string, std::vector<std::string>> types;  // system letter -> codes
  std::map<std::tuple<long long, std::string, std::string>, double> values;  // tow in 100 ns
  std::size_t epochs = 0;
};
long long key(const GpsTime& t) {
  return std::llround(t.tow_s * 1e7);
}
Obs readObs(const std::string& text) {
  Obs o;
  std::istringstream in(text);
  std::string line;
  char last_sys = 0;
  while (std::getline(in, line)) {
    if (line.find("SYS / # / OBS TYPES") != std::string::npos) {
      char sys = line[0];
      if (sys == ' ') sys = last_sys;
      last_sys = sys;
      std::istringstream f(line.substr(7, 53));
      for (std::string c; f >> c;)
        o.types[std::string(1, sys)].push_back(c);
    }
    if (line.find("END OF HEADER") != std::string::npos) break;
  }
  long long t = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '>') {
      int y, mo, d, h, mi;
      double s;
      std::istringstream f(line.substr(1));
      f >> y >> mo >> d >> h >> mi >> s;
      t = key(GpsTime::fromCalendar(y, mo, d, h, mi, s));
      ++o.epochs;
      continue;
    }
    const std::string sat = line.substr(0, 3);
    const auto& codes = o.types[sat.substr(0, 1)];
    for (std::size_t k = 0; k < codes.size(); ++k) {
      const std::size_t at = 3 + 16 * k;
      if (at + 14 > line.size()) break;
      const std::string field = line.substr(at, 14);
      if (field.find_first_not_of(' ') == std::string::npos) continue;
      o.values[{t, sat, codes[k]}] = std::stod(field);
    }
  }
  return o;
}

// RTKLIB's RINEX code of a u-blox signal (gnssId, sigId), as its ubx.c names them.
std::string bandCode(int gnss, int sig, bool old_generation) {
  if (old_generation) return "1C";
  switch (gnss) {
    case 0:
      return sig == 0 ? "1C" : sig == 3 ? "2L" : sig == 4 ? "2S" : sig == 6 ? "5I" : "5Q";
    case 1:
      return "1C";
    case 2:
      return sig == 0 ? "1C" : sig == 1 ? "1B" : sig == 5 ? "7I" : "7Q";
    case 3:
      return sig == 0 || sig == 1 ? "2I" : "7I";
    case 5:
      return sig == 0 ? "1C" : sig == 4 ? "2S" : "2L";
    case 6:
      return sig == 0 ? "1C" : "2C";
    default:
      return "";
  }
}
std::string satName(int gnss, int sv) {
  char buf[8];
  const char sys = ubx::systemLetter(gnss);
  int prn = sv;
  if (gnss == 1) prn = sv - 100;  // SBAS PRN 120.. as S20..
  if (gnss == 5 && sv >= 193) prn = sv - 192;
  std::snprintf(buf, sizeof buf, "%c%02d", sys, prn);
  return buf;
}

struct Compared {
  std::size_t values = 0, epochs = 0;
  std::map<std::string, std::size_t> per_kind;
};

// Every value convbin printed equals the decoded one to the printed precision (0.001).
Compared compareObservations(const std::vector<ubx::Message>& msgs, const Obs& rinex) {
  Compared c;
  std::map<std::tuple<long long, std::string, std::string>, double> mine;
  for (const auto& m : msgs) {
    const auto* e = std::get_if<ubx::RawEpoch>(&m);
    if (!e || e->time.week == 0) continue;
    const long long t = key(e->time);
    ++c.epochs;
    for (const auto& r : e->meas) {
      const std::string band = bandCode(r.gnss_id, r.sig_id, e->old_generation);
      if (band.empty()) continue;
      const std::string sat = satName(r.gnss_id, r.sv_id);
      // RTKLIB's rules: no pseudorange unless valid; no phase unless valid and its standard
      // deviation index at most 5 (the older generation: every value kept).
      if (e->old_generation || r.pseudorangeValid()) mine[{t, sat, "C" + band}] = r.pseudorange_m;
      if (e->old_generation ||
          (r.phaseValid() && r.carrier_phase_cycles != -0.5 && r.cp_stdev <= 5))
        mine[{t, sat, "L" + band}] = r.carrier_phase_cycles;
      mine[{t, sat, "D" + band}] = r.doppler_hz;
      mine[{t, sat, "S" + band}] = r.cn0_dbhz;
    }
  }
  for (const auto& [k, v] : rinex.values) {
    const auto it = mine.find(k);
    if (it == mine.end()) {
      ADD_FAILURE() << "convbin has " << std::get<1>(k) << " " << std::get<2>(k) << " at tow "
                    << std::get<0>(k) * 1e-7 << " that the decoder has not";
      continue;
    }
    const double tol = 0.0005 + 1e-12 * std::abs(v);
    EXPECT_LE(std::abs(it->second - v), tol)
        << std::get<1>(k) << " " << std::get<2>(k) << " at tow " << std::get<0>(k) * 1e-7
        << ": decoded " << it->second << ", convbin " << v;
    ++c.values;
    ++c.per_kind[std::get<2>(k).substr(0, 1)];
  }
  return c;
}

// The ephemerides the driver would get from a u-blox log (core/gnss receiver_stream.hpp).
std::vector<GpsEphemeris> assemble(const std::vector<uint8_t>& bytes,
                                   std::map<std::string, uint64_t>* counts) {
  ReceiverStream rs(ReceiverProtocol::kUbx, 0);
  std::vector<ReceiverEvent> ev;
  rs.feed(bytes.data(), bytes.size(), &ev);
  std::vector<GpsEphemeris> out;
  for (const auto& e : ev)
    if (e.kind == ReceiverEvent::Kind::kEphemeris) out.push_back(e.ephemeris);
  *counts = rs.counts();
  return out;
}

void compareEphemerides(const std::vector<GpsEphemeris>& mine, const RinexNav& nav) {
  ASSERT_FALSE(nav.gps.empty());
  auto near = [](double a, double b) {
    return std::abs(a - b) <= 1e-11 * std::max(1.0, std::abs(b)) + 1e-24;
  };
  std::size_t matched = 0;
  for (const auto& r : nav.gps) {
    const GpsEphemeris* e = nullptr;
    for (const auto& m : mine)
      if (m.prn == r.prn && m.iode == r.iode && m.toe.week == r.toe.week &&
          m.toe.tow_s == r.toe.tow_s)
        e = &m;
    ASSERT_NE(e, nullptr) << "convbin's ephemeris of G" << r.prn << " iode " << r.iode
                          << " was not assembled";
    const std::pair<const char*, std::pair<double, double>> fields[] = {
        {"af0", {e->af0_s, r.af0_s}},
        {"af1", {e->af1_sps, r.af1_sps}},
        {"af2", {e->af2_sps2, r.af2_sps2}},
        {"crs", {e->crs_m, r.crs_m}},
        {"dn", {e->delta_n_radps, r.delta_n_radps}},
        {"m0", {e->m0_rad, r.m0_rad}},
        {"cuc", {e->cuc_rad, r.cuc_rad}},
        {"e", {e->e, r.e}},
        {"cus", {e->cus_rad, r.cus_rad}},
        {"sqrtA", {e->sqrt_a_sqrtm, r.sqrt_a_sqrtm}},
        {"cic", {e->cic_rad, r.cic_rad}},
        {"omega0", {e->omega0_rad, r.omega0_rad}},
        {"cis", {e->cis_rad, r.cis_rad}},
        {"i0", {e->i0_rad, r.i0_rad}},
        {"crc", {e->crc_m, r.crc_m}},
        {"omega", {e->omega_rad, r.omega_rad}},
        {"omegadot", {e->omega_dot_radps, r.omega_dot_radps}},
        {"idot", {e->idot_radps, r.idot_radps}},
        {"tgd", {e->tgd_s, r.tgd_s}},
        {"iodc", {e->iodc, r.iodc}},
        {"health", {double(e->health), double(r.health)}},
        {"ura", {e->sv_accuracy_m, r.sv_accuracy_m}},
        {"toc", {e->toc.tow_s, r.toc.tow_s}},
    };
    for (const auto& [name, v] : fields)
      EXPECT_TRUE(near(v.first, v.second)) << "G" << r.prn << " iode " << r.iode << " " << name
                                           << ": decoded " << v.first << ", convbin " << v.second;
    ++matched;
  }
  std::cout << matched << " GPS ephemerides equal to convbin's\n";
}

}  // namespace

TEST(ReceiverRtklib, ModernUbloxObservationsAndEphemeridesEqualConvbin) {
  const std::string file = kData + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx";
  const fs::path dir = convbin(file, "walk");
  ubx::Decoder d;
  std::vector<ubx::Message> msgs;
  const auto bytes = readBytes(file);
  d.feed(bytes.data(), bytes.size(), &msgs);
  const Obs rinex = readObs(readText((dir / "x.obs").string()));
  Compared c = compareObservations(msgs, rinex);
  std::cout << c.epochs << " epochs, " << c.values << " values equal to convbin's (C "
            << c.per_kind["C"] << ", L " << c.per_kind["L"] << ", D " << c.per_kind["D"] << ", S "
            << c.per_kind["S"] << "), systems";
  for (const auto& [sys, codes] : rinex.types)
    std::cout << " " << sys << ":" << codes.size();
  std::cout << "\n";
  EXPECT_EQ(c.epochs, 536u);
  EXPECT_EQ(rinex.epochs, 536u);
  EXPECT_GT(c.values, 20000u);
  EXPECT_GE(rinex.types.size(), 3u);  // GPS, Galileo, SBAS
  std::map<std::string, uint64_t> counts;
  const auto eph = assemble(bytes, &counts);
  EXPECT_EQ(counts.count("lnav_rejected_parity"), 0u);
  compareEphemerides(eph, parseRinexNav(readText((dir / "x.nav").string()), "x.nav"));
  fs::remove_all(dir);
}

TEST(ReceiverRtklib, OlderUbloxObservationsAndEphemeridesEqualConvbin) {
  const std::string file = kData + "/rtklib_rcvraw/ubx_20080526.ubx";
  const fs::path dir = convbin(file, "old");
  ubx::Decoder d;
  std::vector<ubx::Message> msgs;
  const auto bytes = readBytes(file);
  d.feed(bytes.data(), bytes.size(), &msgs);
  const Obs rinex = readObs(readText((dir / "x.obs").string()));
  const Compared c = compareObservations(msgs, rinex);
  std::cout << c.epochs << " epochs, " << c.values << " values equal to convbin's\n";
  EXPECT_EQ(rinex.epochs, 237u);
  EXPECT_GT(c.values, 5000u);
  std::map<std::string, uint64_t> counts;
  compareEphemerides(assemble(bytes, &counts),
                     parseRinexNav(readText((dir / "x.nav").string()), "x.nav"));
  fs::remove_all(dir);
}

// The walk's reference solution was made from its NAV-PVT messages: each of the 536 epochs
// equals the decoded message to the file's printed precision. Its epoch is the message's UTC
// time plus the leap seconds printed truncated to the millisecond (iTOW - 1 ms here), and its
// height column is NAV-PVT's height above mean sea level (hMSL), not the ellipsoidal one.
TEST(ReceiverRtklib, WalkNavPvtEqualsItsReferencePosFile) {
  ubx::Decoder d;
  std::vector<ubx::Message> msgs;
  const auto bytes = readBytes(kData + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx");
  d.feed(bytes.data(), bytes.size(), &msgs);
  std::map<long long, ubx::NavPvt> pvt;  // GPS tow in ms
  for (const auto& m : msgs)
    if (const auto* v = std::get_if<ubx::NavPvt>(&m)) pvt[v->itow_ms] = *v;
  std::istringstream in(readText(kData + "/gnss_imu_walk_rtklibexplorer/gnss_1730_sf.pos"));
  std::string line;
  std::size_t n = 0, fixed = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream f(line);
    std::string date, time;
    double lat, lon, h;
    int q;
    f >> date >> time >> lat >> lon >> h >> q;
    int y, mo, dd, hh, mi;
    double s;
    std::sscanf(date.c_str(), "%d/%d/%d", &y, &mo, &dd);
    std::sscanf(time.c_str(), "%d:%d:%lf", &hh, &mi, &s);
    const long long tow_ms = std::llround(GpsTime::fromCalendar(y, mo, dd, hh, mi, s).tow_s * 1000);
    auto it = pvt.lower_bound(tow_ms - 2);
    ASSERT_TRUE(it != pvt.end() && std::llabs(static_cast<long long>(it->first) - tow_ms) <= 2)
        << "no NAV-PVT at " << line.substr(0, 23);
    EXPECT_NEAR(it->second.lat_deg, lat, 5.1e-8) << line.substr(0, 23);
    EXPECT_NEAR(it->second.lon_deg, lon, 5.1e-8) << line.substr(0, 23);
    EXPECT_NEAR(it->second.hmsl_m, h, 5e-7) << line.substr(0, 23);
    // The solution quality: 1 fixed, 2 float.
    EXPECT_EQ(q == 1, it->second.carrierSolution() == 2) << line.substr(0, 23);
    fixed += q == 1;
    ++n;
  }
  EXPECT_EQ(n, 536u);
  EXPECT_EQ(fixed, 349u);
}

// The gnss driver's source ubx on the walk: its single-point fixes equal rnx2rtkp's on convbin's
// RINEX of the same file, with the same models (GPS only, no ionosphere: the log has no
// Klobuchar page, Saastamoinen, 15 deg mask), within the precision rnx2rtkp prints; and their
// horizontal RMS against the receiver's RTK-fixed epochs is RTKLIB's. With `ephemerides:
// received` each epoch has only the ephemerides sent before it: no fix until four satellites'
// are in (about 95 s into this log).
TEST(ReceiverRtklib, WalkSinglePointFromUbxEqualsRnx2rtkp) {
  setenv("FUSION_DOMAIN_ID", std::to_string(fusion::test::testDomain()).c_str(), 1);
  const fs::path dir = convbin(kData + "/gnss_imu_walk_rtklibexplorer/gnss_1730.ubx", "walkspp");
  {
    std::ofstream conf(dir / "spp.conf");
    conf << "pos1-posmode=single\npos1-ionoopt=off\npos1-tropopt=saas\npos1-navsys=1\n"
            "pos1-elmask=15\nout-timesys=gpst\nout-timeform=tow\n";
  }
  const std::string cmd = "rnx2rtkp -k " + (dir / "spp.conf").string() + " -o " +
                          (dir / "spp.pos").string() + " " + (dir / "x.obs").string() + " " +
                          (dir / "x.nav").string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::map<double, std::array<double, 3>> rtklib;  // GPS tow -> lat, lon, h
  {
    std::istringstream in(readText((dir / "spp.pos").string()));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '%') continue;
      std::istringstream f(line);
      double week, tow, lat, lon, h;
      f >> week >> tow >> lat >> lon >> h;
      rtklib[tow] = {lat, lon, h};
    }
  }
  const std::string launch = std::string(FUSION_TEST_LAUNCH_DIR) + "/walk_ubx_gnss.yaml";
  auto fixes = [&](const std::string& mode) {
    const std::string out = (dir / ("run_" + mode)).string();
    fusion::test::launchToEnd(launch, out,
                              {"components.gnss.parameters.ephemerides=" + mode,
                               "components.recorder.parameters.run_name=walk"});
    std::map<double, std::array<double, 3>> m;  // GPS tow -> lat, lon, h
    std::istringstream in(readText(out + "/walk/gnss.csv"));
    std::string line;
    std::getline(in, line);
    const double week_start_unix = 315964800.0 + 2381 * 604800.0;
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string t, lat, lon, h;
      std::getline(f, t, ',');
      std::getline(f, lat, ',');
      std::getline(f, lon, ',');
      std::getline(f, h, ',');
      m[std::stoll(t) * 1e-9 + 18 - week_start_unix] = {std::stod(lat), std::stod(lon),
                                                        std::stod(h)};
    }
    return m;
  };
  const double kR = 6378137.0, kDeg = M_PI / 180;
  auto horizontal = [&](const std::array<double, 3>& a, double lat, double lon) {
    return std::hypot((a[0] - lat) * kDeg * kR, (a[1] - lon) * kDeg * kR * std::cos(lat * kDeg));
  };
  auto nearest = [](const std::map<double, std::array<double, 3>>& m, double t) {
    auto it = m.lower_bound(t - 0.05);
    return it != m.end() && std::abs(it->first - t) < 0.05 ? it : m.end();
  };
  const auto ours = fixes("file");
  EXPECT_EQ(ours.size(), rtklib.size());
  double worst_h = 0, worst_v = 0;
  for (const auto& [t, p] : ours) {
    const auto it = nearest(rtklib, t);
    ASSERT_NE(it, rtklib.end()) << "rnx2rtkp has no solution at tow " << t;
    worst_h = std::max(worst_h, horizontal(p, it->second[0], it->second[1]));
    worst_v = std::max(worst_v, std::abs(p[2] - it->second[2]));
  }
  std::cout << ours.size() << " fixes; against rnx2rtkp's: at most " << worst_h * 1e3
            << " mm horizontal, " << worst_v * 1e3 << " mm vertical\n";
  EXPECT_LT(worst_h, 0.005);
  EXPECT_LT(worst_v, 0.01);
  // Against the receiver's RTK-fixed epochs (the reference .pos, NAV-PVT): both the same RMS.
  std::map<double, std::array<double, 3>> fixed;
  {
    std::istringstream in(readText(kData + "/gnss_imu_walk_rtklibexplorer/gnss_1730_sf.pos"));
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '%') continue;
      std::istringstream f(line);
      std::string date, time;
      double lat, lon, h, q;
      f >> date >> time >> lat >> lon >> h >> q;
      int y, mo, dd, hh, mi;
      double sec;
      std::sscanf(date.c_str(), "%d/%d/%d", &y, &mo, &dd);
      std::sscanf(time.c_str(), "%d:%d:%lf", &hh, &mi, &sec);
      if (q == 1) fixed[GpsTime::fromCalendar(y, mo, dd, hh, mi, sec).tow_s] = {lat, lon, h};
    }
  }
  auto rms = [&](const std::map<double, std::array<double, 3>>& sol, std::size_t* n) {
    double s2 = 0;
    *n = 0;
    for (const auto& [t, p] : sol) {
      const auto it = nearest(fixed, t);
      if (it == fixed.end()) continue;
      s2 += std::pow(horizontal(p, it->second[0], it->second[1]), 2);
      ++*n;
    }
    return *n ? std::sqrt(s2 / static_cast<double>(*n)) : NAN;
  };
  std::size_t n_ours = 0, n_rtklib = 0;
  const double rms_ours = rms(ours, &n_ours), rms_rtklib = rms(rtklib, &n_rtklib);
  std::cout << "horizontal RMS against the " << n_ours << " RTK-fixed epochs: " << rms_ours
            << " m (rnx2rtkp: " << rms_rtklib << " m over " << n_rtklib << ")\n";
  EXPECT_EQ(n_ours, 349u);
  EXPECT_NEAR(rms_ours, rms_rtklib, 0.01);
  // As the receiver had them: no fix before the fourth satellite's ephemeris.
  const auto live = fixes("received");
  std::cout << live.size() << " fixes with the ephemerides as received\n";
  EXPECT_GT(live.size(), 0u);
  EXPECT_LT(live.size(), ours.size() / 4);
  EXPECT_GT(live.begin()->first, ours.begin()->first + 60);
  fs::remove_all(dir);
}

// RTCM 3 (RTKLIB's own test stream from station GMSD, 2012): convbin writes only its BeiDou MSM7
// observations (the GPS, GLONASS and QZSS MSM7 of this early stream carry the same epoch value
// as the BeiDou ones, whose BDT is 14 s behind GPS time, and convbin writes none of them);
// every value it printed equals the decoded one, and the 1019 GPS ephemerides its navigation
// file's. The other systems' MSMs are decoded and counted.
TEST(ReceiverRtklib, Rtcm3MsmObservationsAndEphemeridesEqualConvbin) {
  const std::string file = kData + "/rtklib_rcvraw/GMSD7_20121014.rtcm3";
  const fs::path dir = convbin(file, "rtcm3", "rtcm3", "-tr 2012/10/14 00:00:00");
  rtcm3::Decoder d(1710);
  std::vector<rtcm3::Message> msgs;
  const auto bytes = readBytes(file);
  for (std::size_t i = 0; i < bytes.size(); i += 1000)
    d.feed(bytes.data() + i, std::min<std::size_t>(1000, bytes.size() - i), &msgs);
  // (tow in 100 ns, satellite, code) -> value, BeiDou on GPS time (BDT + 14 s).
  std::map<std::tuple<long long, std::string, std::string>, double> mine;
  std::map<char, std::size_t> signals;
  std::vector<GpsEphemeris> eph;
  for (const auto& m : msgs) {
    if (const auto* e = std::get_if<rtcm3::GpsEphemerisMessage>(&m)) eph.push_back(e->eph);
    const auto* x = std::get_if<rtcm3::Msm>(&m);
    if (!x) continue;
    signals[x->system] += x->signals.size();
    if (x->system != 'C') continue;
    const double tow = std::fmod(x->epoch_ms * 1e-3 + 14.0, kSecondsPerWeek);
    const long long t = std::llround(tow * 1e7);
    for (const auto& g : x->signals) {
      char sat[8];
      std::snprintf(sat, sizeof sat, "C%02d", g.prn);
      mine[{t, sat, "C" + g.code}] = g.pseudorange_m;
      mine[{t, sat, "L" + g.code}] = g.phase_cycles;
      // RTKLIB keeps a Doppler in single precision (its obs record's float): 2139.5625863 Hz
      // is 2139.5625 there and prints 2139.562.
      mine[{t, sat, "D" + g.code}] = static_cast<float>(g.doppler_hz);
      mine[{t, sat, "S" + g.code}] = g.cn0_dbhz;
    }
  }
  Obs rinex = readObs(readText((dir / "x.obs").string()));
  std::size_t compared = 0;
  for (const auto& [k, v] : rinex.values) {
    const auto key =
        std::make_tuple(std::llround(std::fmod(std::get<0>(k) * 1e-7, kSecondsPerWeek) * 1e7),
                        std::get<1>(k), std::get<2>(k));
    const auto it = mine.find(key);
    ASSERT_NE(it, mine.end()) << std::get<1>(k) << " " << std::get<2>(k) << " at "
                              << std::get<0>(k) * 1e-7;
    // C/N0 in 1/16 dB-Hz, RTKLIB keeps 0.001: 44.3125 prints 44.313, the decoded 44.3125.
    EXPECT_LE(std::abs(it->second - v), 0.0005 + 1e-9 + 1e-12 * std::abs(v))
        << std::get<1>(k) << " " << std::get<2>(k) << ": decoded " << it->second << ", convbin "
        << v;
    ++compared;
  }
  std::cout << rinex.epochs << " epochs, " << compared
            << " BeiDou values equal to convbin's; signals decoded: GPS " << signals['G']
            << ", GLONASS " << signals['R'] << ", QZSS " << signals['J'] << ", BeiDou "
            << signals['C'] << "\n";
  EXPECT_EQ(rinex.epochs, 257u);
  EXPECT_GT(compared, 10000u);
  EXPECT_GT(signals['G'], 0u);
  EXPECT_GT(signals['R'], 0u);
  EXPECT_GT(signals['J'], 0u);
  EXPECT_EQ(d.counts().count("crc"), 0u);
  compareEphemerides(eph, parseRinexNav(readText((dir / "x.nav").string()), "x.nav"));
  fs::remove_all(dir);
}
