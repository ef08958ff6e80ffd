// `fusion evaluate RUN --reference FIXES` on a synthetic run with known answers: a vehicle driving
// east at 10 m/s (heading 90 deg), its estimate 0.3 m north of the truth while it has GNSS, and
// drifting north at 0.2 m/s through a 15 s gap in the fixes it was given; the reference fixes at
// 4 Hz, a quarter period off the estimate's 10 Hz grid, at an antenna 1.5 m forward and 1 m above
// the IMU. Every figure the command prints is checked against its closed form:
// - with GNSS: 0.300 m (the estimate interpolated at the fix times; the antenna through the
//   attitude: without the lever arm it would be hypot(0.3, 1.5) = 1.530 m);
// - the drift at the last withheld fix (34.875 s): 0.3 + 0.2 * 14.875 = 3.275 m;
// - the master takes its first local's lever arm from the run's launch.yaml; --lever-arm wins;
// - at a fix the estimator fused, its estimate jumps: the figure takes the estimate after the
//   jump (the next epoch moved back by its velocity), not an interpolation across the jump.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "evaluate_table.hpp"
#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "process.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;
namespace wgs = fusion::nav::wgs84;
using fusion::nav::Vec3;

namespace {

const std::string kFusion = FUSION_CLI;
const wgs::Geodetic kOrigin = wgs::fromDegrees(40.1, -105.15, 1600.0);

// IMU truth at t (s): east at 10 m/s.
Vec3 truthNed(double t) {
  return Vec3(0, 10.0 * t, 0);
}
// The estimate's error (north, m).
double errorNorth(double t) {
  return t > 20.0 && t < 35.0 ? 0.3 + 0.2 * (t - 20.0) : 0.3;
}

void writeFix(std::ofstream& f, double t, const Vec3& ned) {
  const wgs::Geodetic g = wgs::nedToGeodetic(ned, kOrigin);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld,%.12f,%.12f,%.6f\n", std::llround(t * 1e9),
                g.lat_rad * 180 / M_PI, g.lon_rad * 180 / M_PI, g.h_m);
  f << buf;
}

std::string makeRun(const std::string& dir) {
  fsys::remove_all(dir);
  fsys::create_directories(dir);
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);  // yaw 90 deg
  for (const char* name : {"nav_local.csv", "nav_master.csv"}) {
    std::ofstream f(dir + "/" + name);
    f << "t_ns,lat_deg,lon_deg,alt_m,qw,qx,qy,qz\n";
    for (int k = 0; k <= 600; ++k) {
      const double t = 0.1 * k;
      const wgs::Geodetic g = wgs::nedToGeodetic(truthNed(t) + Vec3(errorNorth(t), 0, 0), kOrigin);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%lld,%.12f,%.12f,%.6f,%.12f,0,0,%.12f\n",
                    std::llround(t * 1e9), g.lat_rad * 180 / M_PI, g.lon_rad * 180 / M_PI, g.h_m, c,
                    s);
      f << buf;
    }
  }
  // Antenna: 1.5 m forward (east at heading 90 deg) and 1 m up.
  const Vec3 antenna(0, 1.5, -1.0);
  std::ofstream used(dir + "/gnss.csv"), ref(dir + "/gnss_ref.csv");
  used << "t_ns,lat_deg,lon_deg,alt_m\n";
  ref << "t_ns,lat_deg,lon_deg,alt_m\n";
  for (int k = 0; k <= 240; ++k) {
    const double t = 0.25 * k;
    if (t <= 20.0 || t >= 35.0) writeFix(used, t, truthNed(t) + antenna);
  }
  for (int k = 0; k < 240; ++k) {
    const double t = 0.125 + 0.25 * k;
    writeFix(ref, t, truthNed(t) + antenna);
  }
  std::ofstream(dir + "/launch.yaml")
      << "vehicle: synthetic\ncomponents:\n"
      << "  local: {type: ins_filter, parameters: {lever_arm_m: [1.5, 0.0, -1.0]}}\n"
      << "  master: {type: integration_filter, parameters: {locals: \"local\"}}\n";
  return dir;
}

struct Figures {
  double rmse = NAN, drift = NAN;
  long epochs = 0;
  int gaps = 0;
};
Figures figures(const std::string& out, const std::string& name) {
  Figures f;
  std::smatch m;
  const std::regex line(name + R"( +with GNSS: RMSE ([0-9.]+) m over ([0-9]+) epochs[^\n]*)");
  if (!std::regex_search(out, m, line)) return f;
  f.rmse = std::stod(m[1]);
  f.epochs = std::stol(m[2]);
  const std::string l = m[0];
  const std::regex gap(R"(gap: ([0-9.]+) m)");
  for (auto it = std::sregex_iterator(l.begin(), l.end(), gap); it != std::sregex_iterator();
       ++it, ++f.gaps)
    f.drift = std::stod((*it)[1]);
  return f;
}

std::string evaluate(const std::string& dir, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {kFusion, "evaluate", dir, "--reference", "gnss_ref.csv"};
  args.insert(args.end(), extra.begin(), extra.end());
  Process p(args, dir + "-evaluate.log");
  const auto st = p.wait(30s);
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << p.log();
  return p.log();
}

// A run whose reference fixes are the very fixes the estimator fused (0.05 s off its 10 Hz grid):
// 0.3 m north of the truth with GNSS, drifting 0.2 m/s north through a gap, and back to 0.3 m by
// the update at the first fix after it (35.05 s), with velocities in the estimate.
std::string makeJumpRun(const std::string& dir) {
  fsys::remove_all(dir);
  fsys::create_directories(dir);
  auto err = [](double t) { return t > 20.05 && t < 35.05 ? 0.3 + 0.2 * (t - 20.05) : 0.3; };
  {
    std::ofstream f(dir + "/nav_local.csv");
    f << "t_ns,lat_deg,lon_deg,alt_m,qw,qx,qy,qz,vel_n_mps,vel_e_mps,vel_d_mps\n";
    for (int k = 0; k <= 600; ++k) {
      const double t = 0.1 * k;
      const wgs::Geodetic g = wgs::nedToGeodetic(truthNed(t) + Vec3(err(t), 0, 0), kOrigin);
      char buf[240];
      std::snprintf(buf, sizeof buf, "%lld,%.12f,%.12f,%.6f,1,0,0,0,%.3f,10,0\n",
                    std::llround(t * 1e9), g.lat_rad * 180 / M_PI, g.lon_rad * 180 / M_PI, g.h_m,
                    t > 20.05 && t < 35.05 ? 0.2 : 0.0);
      f << buf;
    }
  }
  std::ofstream used(dir + "/gnss.csv"), ref(dir + "/gnss_ref.csv");
  used << "t_ns,lat_deg,lon_deg,alt_m\n";
  ref << "t_ns,lat_deg,lon_deg,alt_m\n";
  for (int k = 0; k < 236; ++k) {
    const double t = 0.05 + 0.25 * k;
    if (t <= 20.05 || t >= 35.05) writeFix(used, t, truthNed(t));
    writeFix(ref, t, truthNed(t));
  }
  return dir;
}

}  // namespace

TEST(EvaluateReference, AFixTheEstimatorFusedIsScoredAfterItsJumpNotAcrossIt) {
  const std::string dir = makeJumpRun("/tmp/fusion-evaluate-jump-" + std::to_string(getpid()));
  const std::string out = evaluate(dir);
  const Figures f = figures(out, "local");
  // Interpolating across the 3.0 m jump at 35.05 s would give 1.8 m there and an RMSE of 0.33 m.
  EXPECT_NEAR(f.rmse, 0.300, 0.0015) << out;
  EXPECT_EQ(f.gaps, 1) << out;
  EXPECT_NEAR(f.drift, 0.3 + 0.2 * 14.75, 0.006) << out << ": at the last withheld fix, 34.8 s";
  EXPECT_NE(out.find("gaps covered 1 of 1, drift mean 3.25 m"), std::string::npos) << out;
  fsys::remove_all(dir);
}

TEST(EvaluateReference, EveryFigureIsItsClosedFormOnASyntheticRun) {
  const std::string dir = makeRun("/tmp/fusion-eval-ref-" + std::to_string(getpid()));
  const std::string out = evaluate(dir);
  std::printf("%s", out.c_str());
  EXPECT_NE(out.find("1 GNSS gaps > 5 s"), std::string::npos) << out;
  for (const char* name : {"local", "master"}) {
    const Figures f = figures(out, name);
    EXPECT_NEAR(f.rmse, 0.300, 0.0015) << name;
    EXPECT_EQ(f.epochs, 180) << name << ": 240 fixes, 60 of them inside the gap";
    EXPECT_EQ(f.gaps, 1) << name;
    EXPECT_NEAR(f.drift, 3.275, 0.006) << name << ": at the last withheld fix, 34.875 s";
  }
  // --lever-arm 0,0,0: the IMU's position against the antenna's fixes, 1.5 m behind.
  const Figures none = figures(evaluate(dir, {"--lever-arm", "0,0,0"}), "local");
  EXPECT_NEAR(none.rmse, std::hypot(0.3, 1.5), 0.002);
  fsys::remove_all(dir);
}

TEST(EvaluateReference, ABadLeverArmIsRefused) {
  const std::string dir = makeRun("/tmp/fusion-eval-ref-bad-" + std::to_string(getpid()));
  Process p({kFusion, "evaluate", dir, "--reference", "gnss_ref.csv", "--lever-arm", "1,2"},
            dir + "-evaluate.log");
  const auto st = p.wait(30s);
  ASSERT_TRUE(st && WIFEXITED(*st));
  EXPECT_EQ(WEXITSTATUS(*st), 2);
  EXPECT_NE(p.log().find("--lever-arm: needs X,Y,Z in m (body frame), got '1,2'"),
            std::string::npos)
      << p.log();
  fsys::remove_all(dir);
}

// `fusion evaluate RUN --truth FILE` with a local reference (motion capture style): a vehicle on a
// 20 m circle at 2 m/s, its attitude the path's heading; the reference is the truth in a world
// frame of its own (world -> NED: roll 1, pitch -2, yaw 30 deg, offset [5, -3, 1] m) at 100 Hz,
// the estimate at 10 Hz. The estimate equals the truth for the first 10 s (the default window)
// and is 0.4 m north of it afterwards: the alignment is recovered exactly, and after --skip 10
// the horizontal RMSE is 0.4 m, velocity and attitude errors zero.
TEST(EvaluateTruth, ALocalReferenceIsAlignedOverItsWindowAndScoredAfterIt) {
  namespace fn = fusion::nav;
  const std::string dir = "/tmp/fusion-evaluate-truth-" + std::to_string(getpid());
  fsys::remove_all(dir);
  fsys::create_directories(dir);
  auto pos = [](double t) { return Vec3(20 * std::sin(0.1 * t), 20 * (1 - std::cos(0.1 * t)), 0); };
  auto vel = [](double t) { return Vec3(2 * std::cos(0.1 * t), 2 * std::sin(0.1 * t), 0); };
  auto att = [](double t) { return fn::quaternionFromEuler({0.1 * t, 0, 0}); };
  {
    std::ofstream f(dir + "/nav_est.csv");
    f << "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps,qw,qx,qy,qz";
    for (int i = 0; i < 9; ++i)
      for (int j = i; j < 9; ++j)
        f << ",cov_" << i << "_" << j;
    f << "\n";
    for (int k = 0; k <= 400; ++k) {
      const double t = 0.1 * k;
      const Vec3 e = t > 10.0 ? Vec3(0.4, 0, 0) : Vec3::Zero();
      const wgs::Geodetic g = wgs::nedToGeodetic(pos(t) + e, kOrigin);
      const fn::Quat q = att(t);
      char buf[320];
      std::snprintf(buf, sizeof buf, "%lld,%.12f,%.12f,%.6f,%.9f,%.9f,0,%.12f,%.12f,%.12f,%.12f",
                    std::llround(t * 1e9), g.lat_rad * 180 / M_PI, g.lon_rad * 180 / M_PI, g.h_m,
                    vel(t).x(), vel(t).y(), q.w(), q.x(), q.y(), q.z());
      f << buf;
      for (int i = 0; i < 9; ++i)
        for (int j = i; j < 9; ++j)
          f << (i == j ? ",0.01" : ",0");
      f << "\n";
    }
  }
  const fn::Quat R_nw = fn::quaternionFromEuler({30 * M_PI / 180, -2 * M_PI / 180, M_PI / 180});
  const Vec3 d(5, -3, 1);
  {
    std::ofstream f(dir + "/mocap.csv");
    f << "t_ns,x_m,y_m,z_m,qw,qx,qy,qz\n";
    for (int k = 0; k <= 4000; ++k) {
      const double t = 0.01 * k - 0.0037;  // its own clock, off the estimate's grid
      const Vec3 p = R_nw.conjugate() * (pos(t) - d);
      const fn::Quat q = (R_nw.conjugate() * att(t)).normalized();
      char buf[240];
      std::snprintf(buf, sizeof buf, "%lld,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n",
                    std::llround(t * 1e9), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
      f << buf;
    }
  }
  Process p({kFusion, "evaluate", dir, "--skip", "10", "--truth", dir + "/mocap.csv"},
            dir + "-evaluate.log");
  const auto st = p.wait(30s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << p.log();
  const std::string out = p.log();
  std::printf("%s", out.c_str());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(R"(world frame -> NED for est: roll ([-0-9.]+) pitch ([-0-9.]+) yaw ([-0-9.]+) )"
                 R"(deg, offset \[([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\] m, from ([0-9]+) epochs)")))
      << out;
  EXPECT_NEAR(std::stod(m[1]), 1.0, 0.002);
  EXPECT_NEAR(std::stod(m[2]), -2.0, 0.002);
  EXPECT_NEAR(std::stod(m[3]), 30.0, 0.002);
  // The offset puts the world origin in NED at the estimate's first epoch (the origin itself).
  EXPECT_NEAR(std::stod(m[4]), 5.0, 0.002);
  EXPECT_NEAR(std::stod(m[5]), -3.0, 0.002);
  EXPECT_NEAR(std::stod(m[6]), 1.0, 0.002);
  EXPECT_EQ(m[7], "101") << "epochs 0 .. 10 s at 10 Hz";
  // The scores, from the library the CLI printed them from; the CLI printed exactly its text.
  fusion::app::TruthSource ts;
  ts.file = dir + "/mocap.csv";
  const fusion::app::Evaluation ev = fusion::app::evaluate(dir, 10, ts);
  EXPECT_NE(out.find(ev.text), std::string::npos)
      << "the CLI's output is not the evaluation's text";
  const fusion::app::EstimatorScore* est = ev.estimator("est");
  ASSERT_TRUE(est) << out;
  EXPECT_NEAR(est->hor_m, 0.4, 0.002);
  EXPECT_LT(est->vert_m, 0.002);
  EXPECT_LT(est->vel_mps, 0.002);
  EXPECT_LT(est->att_deg, 0.01);
  EXPECT_EQ(est->epochs, 300);
  // A stated window: 0..8 s, 81 epochs, the same alignment.
  Process w(
      {kFusion, "evaluate", dir, "--skip", "10", "--truth", dir + "/mocap.csv", "--align", "0,8"},
      dir + "-evaluate-window.log");
  ASSERT_TRUE(w.wait(30s).has_value());
  EXPECT_NE(w.log().find("yaw 30.000 deg, offset [5.000, -3.000, 1.000] m, from 81 epochs in "
                         "0.0..8.0 s"),
            std::string::npos)
      << w.log();
  fsys::remove_all(dir);
}

TEST(EvaluateTruth, ATruthFileWithNeitherLayoutIsRefusedByName) {
  const std::string dir = "/tmp/fusion-evaluate-truth-bad-" + std::to_string(getpid());
  fsys::create_directories(dir);
  std::ofstream(dir + "/nav_est.csv") << "t_ns,lat_deg\n";
  std::ofstream(dir + "/ref.csv") << "t_ns,north_m\n0,1\n";
  Process p({kFusion, "evaluate", dir, "--truth", dir + "/ref.csv"}, dir + "-evaluate.log");
  const auto st = p.wait(30s);
  ASSERT_TRUE(st && WIFEXITED(*st));
  EXPECT_NE(WEXITSTATUS(*st), 0);
  EXPECT_NE(p.log().find("neither a geodetic truth"), std::string::npos) << p.log();
  fsys::remove_all(dir);
}

// An attitude estimator (heading_<name>.csv, as the ahrs writes it) against a motion-capture
// reference whose world frame and rigid-body frame both differ from the estimator's (world: yaw
// 30, pitch -2, roll 1 deg; body: roll 180, pitch 5, yaw -90 deg, as a rigid body set up by hand
// would be), on its own clock. The estimate is exact for 10 s, then 2 deg off in heading.
// --body-align recovers both rotations (the body from the relative motions, the world over the
// window) and scores exactly 2 deg of heading and nothing else; without it the body's rotation is
// scored as the estimator's error.
TEST(EvaluateTruth, AnAttitudeEstimatorIsScoredThroughTheWorldAndBodyRotationsOfAMocapReference) {
  namespace fn = fusion::nav;
  const std::string dir = "/tmp/fusion-evaluate-attitude-" + std::to_string(getpid());
  fsys::remove_all(dir);
  fsys::create_directories(dir);
  constexpr double kD = M_PI / 180;
  auto att = [](double t) {
    return fn::quaternionFromEuler(
        {0.3 * t, 0.2 * std::sin(0.45 * t + 1), 0.3 * std::sin(0.7 * t)});
  };
  {
    std::ofstream f(dir + "/heading_ahrs.csv");
    f << "t_ns,heading_rad,std_heading_rad,roll_rad,pitch_rad,std_tilt_rad\n";
    for (int k = 0; k <= 6000; ++k) {
      const double t = 0.01 * k;
      fn::Quat q = att(t);
      if (t > 10.0) q = fn::quaternionFromEuler({2 * kD, 0, 0}) * q;
      const fn::EulerZYX e = fn::eulerFromQuaternion(q);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%lld,%.12f,0.0349,%.12f,%.12f,0.01\n", std::llround(t * 1e9),
                    e.yaw, e.roll, e.pitch);
      f << buf;
    }
  }
  const fn::Quat R_nw = fn::quaternionFromEuler({30 * kD, -2 * kD, 1 * kD});
  const fn::Quat R_rb = fn::quaternionFromEuler({-90 * kD, 5 * kD, 180 * kD});
  {
    std::ofstream f(dir + "/mocap.csv");
    f << "t_ns,x_m,y_m,z_m,qw,qx,qy,qz\n";
    for (int k = 0; k <= 30000; ++k) {
      const double t = 0.002 * k - 0.0007;  // 500 Hz on its own clock
      const fn::Quat q = (R_nw.conjugate() * att(t) * R_rb.conjugate()).normalized();
      char buf[200];
      std::snprintf(buf, sizeof buf, "%lld,0,0,0,%.12f,%.12f,%.12f,%.12f\n", std::llround(t * 1e9),
                    q.w(), q.x(), q.y(), q.z());
      f << buf;
    }
  }
  const std::regex row(
      R"(\nahrs +([0-9]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+)% +([0-9.]+))");
  Process p(
      {kFusion, "evaluate", dir, "--skip", "10", "--truth", dir + "/mocap.csv", "--body-align"},
      dir + "-evaluate.log");
  const auto st = p.wait(30s);
  ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << p.log();
  const std::string out = p.log();
  std::printf("%s", out.c_str());
  // The count says what is scored: the attitude estimator too (it said "0 estimator(s)").
  EXPECT_NE(out.find(": 1 estimator(s) against "), std::string::npos) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(R"(reference body -> ahrs body: roll ([-0-9.]+) pitch ([-0-9.]+) yaw ([-0-9.]+) )"
                 R"(deg \(world: roll ([-0-9.]+) pitch ([-0-9.]+) yaw ([-0-9.]+) deg\))")))
      << out;
  // The rotation applied, whatever its Euler angles' wrap (roll 180 = -180).
  const fn::Quat found =
      fn::quaternionFromEuler({std::stod(m[3]) * kD, std::stod(m[2]) * kD, std::stod(m[1]) * kD});
  EXPECT_LT(Eigen::AngleAxisd(found * R_rb.conjugate()).angle() / kD, 0.05);
  EXPECT_NEAR(std::stod(m[4]), 1.0, 0.05);
  EXPECT_NEAR(std::stod(m[5]), -2.0, 0.05);
  EXPECT_NEAR(std::stod(m[6]), 30.0, 0.05);
  ASSERT_TRUE(std::regex_search(out, m, row)) << out;
  EXPECT_EQ(m[1], "5000") << "epochs after the 10 s skipped";
  EXPECT_LT(std::stod(m[2]), 0.02) << "roll";
  EXPECT_LT(std::stod(m[3]), 0.02) << "pitch";
  EXPECT_NEAR(std::stod(m[4]), 2.0, 0.02) << "heading";
  EXPECT_NEAR(std::stod(m[5]), 2.0, 0.02) << "rotation angle";
  EXPECT_NEAR(std::stod(m[6]), 100.0, 0.01) << "every heading within 5 deg";
  // NEES_h: (2 deg / 0.0349 rad)^2 = 1.0
  EXPECT_NEAR(std::stod(m[7]), 1.0, 0.01);
  // Without --body-align the rigid body's own rotation is scored as error.
  Process q({kFusion, "evaluate", dir, "--skip", "10", "--truth", dir + "/mocap.csv"},
            dir + "-evaluate-nobody.log");
  ASSERT_TRUE(q.wait(30s).has_value());
  const std::string qlog = q.log();
  ASSERT_TRUE(std::regex_search(
      qlog, m, std::regex(R"(\nahrs +[0-9]+ +[0-9.]+ +[0-9.]+ +[0-9.]+ +([0-9.]+))")))
      << qlog;
  EXPECT_GT(std::stod(m[1]), 10.0) << qlog;
  fsys::remove_all(dir);
}
