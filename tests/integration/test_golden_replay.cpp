// Change indication, as PX4's EKF2 change-indication test does: the default vehicle
// (launch_configs/demo.yaml) on the 60 s clocked drive (tests/launch/scenarios/
// short_drive_clocks.yaml: every sensor on its own clock), replayed in one process; the master's,
// the locals' and the centralized filter's estimates at every whole second are compared with the
// committed golden tests/data/golden_default_vehicle/estimates_1hz.csv within stated tolerances
// (kTol below). A change to any estimator's behaviour shows here as a failure naming the
// estimator, the time and the quantity; a change meant to alter the estimates refreshes the
// golden with the one line of tests/data/golden_default_vehicle/README.md:
//
//   FUSION_GOLDEN_REFRESH=1 build/bin/test_golden_replay
//
// A second case shows the comparison fails: a run with the GNSS local's lever arm changed is
// refused.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "launch_to_end.hpp"
#include "read_file.hpp"
#include "test_domain.hpp"

namespace fsys = std::filesystem;

namespace {

const std::string kSource = FUSION_SOURCE_DIR;
const std::string kGolden = kSource + "/tests/data/golden_default_vehicle/estimates_1hz.csv";
const std::vector<std::string> kEstimators = {"master", "local_gnss", "local_mag", "centralized"};

// The golden's columns after `estimator,t_ns` (names of the recorder's nav CSV).
const std::vector<std::string> kColumns = {"lat_deg",
                                           "lon_deg",
                                           "alt_m",
                                           "vel_n_mps",
                                           "vel_e_mps",
                                           "vel_d_mps",
                                           "qw",
                                           "qx",
                                           "qy",
                                           "qz",
                                           "std_n_m",
                                           "std_e_m",
                                           "std_d_m",
                                           "std_vn_mps",
                                           "std_ve_mps",
                                           "std_vd_mps",
                                           "std_att_n_rad",
                                           "std_att_e_rad",
                                           "std_att_d_rad",
                                           "gyro_bias_x_radps",
                                           "gyro_bias_y_radps",
                                           "gyro_bias_z_radps",
                                           "accel_bias_x_mps2",
                                           "accel_bias_y_mps2",
                                           "accel_bias_z_mps2"};

// Tolerances: far above the floating-point differences of another compiler or CPU (the run is
// byte-identical on one machine), far below any change of behaviour.
struct Tolerance {
  double pos_m = 1e-3;    // north, east, down
  double vel_mps = 1e-3;  // each NED component
  double att_deg = 1e-3;  // angle between the attitudes
  double std_rel = 1e-4;  // each standard deviation, relative
  double gyro_bias_radps = 1e-7;
  double accel_bias_mps2 = 1e-6;
} const kTol;

struct Row {
  std::map<std::string, double> v;
};
using Estimates = std::map<std::string, std::map<int64_t, Row>>;  // estimator -> t_ns -> row

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ','))
    out.push_back(f);
  return out;
}

// The whole-second rows of a recorded nav CSV, the golden's columns only.
std::map<int64_t, Row> readNav(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::map<int64_t, Row> rows;
  if (!std::getline(in, line)) return rows;
  const auto head = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < head.size(); ++i)
    col[head[i]] = i;
  for (const auto& c : kColumns)
    if (!col.count(c)) ADD_FAILURE() << path << " has no column " << c;
  while (std::getline(in, line)) {
    const auto f = split(line);
    const int64_t t = std::stoll(f.at(0));
    if (t % 1000000000 != 0) continue;
    Row r;
    for (const auto& c : kColumns)
      r.v[c] = std::stod(f.at(col.at(c)));
    rows[t] = r;
  }
  return rows;
}

Estimates readGolden(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  Estimates e;
  if (!std::getline(in, line)) return e;
  const auto head = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    Row r;
    for (std::size_t i = 2; i < f.size() && i < head.size(); ++i)
      r.v[head[i]] = std::stod(f[i]);
    e[f.at(0)][std::stoll(f.at(1))] = r;
  }
  return e;
}

void writeGolden(const std::string& path, const Estimates& e) {
  std::ofstream out(path);
  out << "estimator,t_ns";
  for (const auto& c : kColumns)
    out << "," << c;
  out << "\n";
  char buf[40];
  for (const auto& name : kEstimators)
    for (const auto& [t, r] : e.at(name)) {
      out << name << "," << t;
      for (const auto& c : kColumns) {
        std::snprintf(buf, sizeof buf, "%.12g", r.v.at(c));
        out << "," << buf;
      }
      out << "\n";
    }
}

// The default vehicle on the clocked 60 s drive, one process, as fast as it goes.
Estimates replay(const std::string& out, const std::vector<std::string>& extra = {}) {
  const std::string scenario = kSource + "/tests/launch/scenarios/short_drive_clocks.yaml";
  std::vector<std::string> sets = {"components.recorder.parameters.run_name=run",
                                   "components.recorder.parameters.record=master/nav,"
                                   "local_gnss/nav,local_mag/nav,centralized/nav",
                                   // as the time-contract test: a slow machine never times out
                                   "components.sync.parameters.max_wait_ms=60000"};
  for (const char* s : {"imu", "mag", "gnss"})
    sets.push_back(std::string("components.") + s + ".parameters.scenario=" + scenario);
  for (const char* f : {"local_gnss", "local_mag", "centralized"})
    sets.push_back(std::string("components.") + f + ".parameters.alignment_s=8");
  sets.insert(sets.end(), extra.begin(), extra.end());
  fusion::test::launchToEnd(kSource + "/launch_configs/demo.yaml", out, sets);
  Estimates e;
  for (const auto& name : kEstimators)
    e[name] = readNav(out + "/run/nav_" + name + ".csv");
  return e;
}

double sq(double x) {
  return x * x;
}

// Every difference beyond its tolerance, one line each (at most `limit`), and the largest
// difference of each quantity over the run.
std::vector<std::string> compare(const Estimates& got, const Estimates& want,
                                 std::size_t limit = 20) {
  std::vector<std::string> bad;
  auto fail = [&](const std::string& s) {
    if (bad.size() < limit) bad.push_back(s);
  };
  constexpr double kR = 6378137.0, kDeg = M_PI / 180;
  for (const auto& name : kEstimators) {
    if (!want.count(name) || want.at(name).empty()) {
      fail("the golden has no epoch of " + name);
      continue;
    }
    const auto& w = want.at(name);
    const auto& g = got.count(name) ? got.at(name) : std::map<int64_t, Row>{};
    if (g.size() != w.size())
      fail(name + ": " + std::to_string(g.size()) + " whole-second epochs, the golden " +
           std::to_string(w.size()));
    double max_pos = 0, max_vel = 0, max_att = 0, max_std = 0;
    for (const auto& [t, wr] : w) {
      const auto it = g.find(t);
      if (it == g.end()) {
        fail(name + " t = " + std::to_string(t * 1e-9) + " s: no estimate (the golden has one)");
        continue;
      }
      const auto& a = it->second.v;
      const auto& b = wr.v;
      char buf[200];
      auto report = [&](const char* what, double d, double tol) {
        if (d > tol) {
          std::snprintf(buf, sizeof buf, "%s t = %.0f s: %s differs by %.3g (tolerance %.3g)",
                        name.c_str(), static_cast<double>(t) * 1e-9, what, d, tol);
          fail(buf);
        }
      };
      const double dn = (a.at("lat_deg") - b.at("lat_deg")) * kDeg * kR;
      const double de =
          (a.at("lon_deg") - b.at("lon_deg")) * kDeg * kR * std::cos(b.at("lat_deg") * kDeg);
      const double dd = -(a.at("alt_m") - b.at("alt_m"));
      for (const auto& [what, d] :
           {std::pair<const char*, double>{"north (m)", dn}, {"east (m)", de}, {"down (m)", dd}}) {
        max_pos = std::max(max_pos, std::fabs(d));
        report(what, std::fabs(d), kTol.pos_m);
      }
      for (const char* c : {"vel_n_mps", "vel_e_mps", "vel_d_mps"}) {
        const double d = std::fabs(a.at(c) - b.at(c));
        max_vel = std::max(max_vel, d);
        report(c, d, kTol.vel_mps);
      }
      // angle between the two attitudes: 2 acos |<qa, qb>|
      const double dot =
          std::fabs(a.at("qw") * b.at("qw") + a.at("qx") * b.at("qx") + a.at("qy") * b.at("qy") +
                    a.at("qz") * b.at("qz")) /
          std::sqrt((sq(a.at("qw")) + sq(a.at("qx")) + sq(a.at("qy")) + sq(a.at("qz"))) *
                    (sq(b.at("qw")) + sq(b.at("qx")) + sq(b.at("qy")) + sq(b.at("qz"))));
      const double att = 2 * std::acos(std::min(1.0, dot)) / kDeg;
      max_att = std::max(max_att, att);
      report("attitude (deg)", att, kTol.att_deg);
      for (const auto& c : kColumns) {
        if (c.rfind("std_", 0) == 0) {
          const double d = std::fabs(a.at(c) - b.at(c)) / std::max(std::fabs(b.at(c)), 1e-12);
          max_std = std::max(max_std, d);
          report(c.c_str(), d, kTol.std_rel);
        } else if (c.rfind("gyro_bias", 0) == 0) {
          report(c.c_str(), std::fabs(a.at(c) - b.at(c)), kTol.gyro_bias_radps);
        } else if (c.rfind("accel_bias", 0) == 0) {
          report(c.c_str(), std::fabs(a.at(c) - b.at(c)), kTol.accel_bias_mps2);
        }
      }
    }
    std::printf(
        "%-12s %3zu epochs; largest differences: position %.2e m, velocity %.2e m/s, "
        "attitude %.2e deg, sigma %.2e (relative)\n",
        name.c_str(), g.size(), max_pos, max_vel, max_att, max_std);
  }
  return bad;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines)
    s += "  " + l + "\n";
  return s;
}

TEST(GoldenReplay, TheDefaultVehicleGivesTheCommittedEstimatesWithinTolerance) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-golden-" + std::to_string(getpid());
  fsys::remove_all(root);
  const Estimates got = replay(root + "/a");
  for (const auto& name : kEstimators)
    ASSERT_GE(got.at(name).size(), 40u) << name << ": too few whole-second epochs in the run";
  const char* refresh = std::getenv("FUSION_GOLDEN_REFRESH");
  if (refresh && std::string(refresh) == "1") {
    writeGolden(kGolden, got);
    std::printf("golden refreshed: %s (commit it with the change that moved it)\n",
                kGolden.c_str());
  }
  ASSERT_TRUE(fsys::exists(kGolden)) << kGolden;
  const auto bad = compare(got, readGolden(kGolden));
  EXPECT_TRUE(bad.empty())
      << "the estimates differ from the golden (first " << bad.size() << "):\n"
      << joined(bad)
      << "if the change is intended: FUSION_GOLDEN_REFRESH=1 build/bin/test_golden_replay, "
         "and commit tests/data/golden_default_vehicle/estimates_1hz.csv with it";
  fsys::remove_all(root);
}

// The comparison can fail: the GNSS local's lever arm 2 cm longer forward (0.50 -> 0.52 m) moves
// its estimates beyond the tolerances, and the failure names what moved.
TEST(GoldenReplay, AChangedEstimatorIsCaughtAndNamed) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-golden-changed-" + std::to_string(getpid());
  fsys::remove_all(root);
  const Estimates got =
      replay(root + "/b", {"components.local_gnss.parameters.lever_arm_m=[0.52, 0.0, -1.2]"});
  const auto bad = compare(got, readGolden(kGolden), 1000);
  ASSERT_FALSE(bad.empty());
  bool named = false;
  for (const auto& l : bad)
    named = named || l.rfind("local_gnss t = ", 0) == 0;
  EXPECT_TRUE(named) << joined(bad);
  fsys::remove_all(root);
}

}  // namespace
