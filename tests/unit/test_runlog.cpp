// fusion::runlog owns nav_<estimator>.csv and truth.csv: what its writers write its readers read
// back bit for bit (NaN where nothing was published), the bytes do not depend on anything but the
// records, and a file that lacks a column is refused naming it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/truth.hpp"

namespace {

namespace fs = std::filesystem;
using fusion::nav::Quat;
using fusion::nav::Vec3;
using fusion::runlog::NavReader;
using fusion::runlog::NavRecord;
using fusion::runlog::NavWriter;
using fusion::runlog::TruthRecord;

fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("fusion-runlog-" + std::to_string(getpid()) + "-" + name);
}

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

fusion::nav::NavEstimate estimate(int64_t t_ns, double k) {
  fusion::nav::NavEstimate e;
  e.t_ns = t_ns;
  e.s.pos = fusion::nav::wgs84::fromDegrees(47.1 + k * 1e-5, 8.2 - k * 1e-5, 400.0 + k / 3);
  e.s.v_n = Vec3(1.0 / 3 + k, -2.0 / 7, 0.1 * k);
  e.s.q_nb = Quat(1, 0.01 * k, -0.02, 0.03).normalized();
  e.bg = Vec3(1e-5 / 3, 2e-5, -k * 1e-6);
  e.ba = Vec3(0.01, -0.02 / 3, 0.03);
  for (int r = 0; r < 15; ++r)
    for (int c = 0; c < 15; ++c)
      e.P(r, c) = r == c ? (r + 1) * 0.1 / 3 : (r + c) * 1e-4 / (1 + std::abs(r - c));
  return e;
}

bool sameBits(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

TEST(Runlog, ANavFileReadsBackBitForBitAndItsBytesAreStable) {
  std::vector<NavRecord> written;
  for (int k = 0; k < 5; ++k)
    written.push_back(fusion::runlog::navRecord(estimate(1'000'000'000LL * k + 123, k)));
  NavRecord partial;  // a covariance that was not published: NaN, kept as NaN
  partial.t_ns = 6'000'000'000;
  partial.lat_deg = 47.0;
  written.push_back(partial);
  const fs::path a = tmp("a.csv"), b = tmp("b.csv");
  for (const auto& p : {a, b}) {
    NavWriter w(p.string());
    for (const auto& r : written)
      w.write(r);
  }
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_EQ(bytes(a).substr(0, bytes(a).find('\n')),
            "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps,qw,qx,qy,qz,std_n_m,"
            "std_e_m,std_d_m,std_vn_mps,std_ve_mps,std_vd_mps,std_att_n_rad,std_att_e_rad,"
            "std_att_d_rad,cov_0_0,cov_0_1,cov_0_2,cov_0_3,cov_0_4,cov_0_5,cov_0_6,cov_0_7,cov_0_8,"
            "cov_1_1,cov_1_2,cov_1_3,cov_1_4,cov_1_5,cov_1_6,cov_1_7,cov_1_8,cov_2_2,cov_2_3,"
            "cov_2_4,cov_2_5,cov_2_6,cov_2_7,cov_2_8,cov_3_3,cov_3_4,cov_3_5,cov_3_6,cov_3_7,"
            "cov_3_8,cov_4_4,cov_4_5,cov_4_6,cov_4_7,cov_4_8,cov_5_5,cov_5_6,cov_5_7,cov_5_8,"
            "cov_6_6,cov_6_7,cov_6_8,cov_7_7,cov_7_8,cov_8_8,gyro_bias_x_radps,gyro_bias_y_radps,"
            "gyro_bias_z_radps,accel_bias_x_mps2,accel_bias_y_mps2,accel_bias_z_mps2,"
            "std_gyro_bias_x_radps,std_gyro_bias_y_radps,std_gyro_bias_z_radps,"
            "std_accel_bias_x_mps2,std_accel_bias_y_mps2,std_accel_bias_z_mps2");
  NavReader r(a.string());
  NavRecord got;
  std::size_t n = 0;
  while (r.next(got)) {
    ASSERT_LT(n, written.size());
    const NavRecord& w = written[n++];
    EXPECT_EQ(got.t_ns, w.t_ns);
    std::vector<double> x = fusion::runlog::navValues(got), y = fusion::runlog::navValues(w);
    ASSERT_EQ(x.size(), fusion::runlog::navColumns().size());
    for (std::size_t i = 0; i < x.size(); ++i)
      EXPECT_TRUE(sameBits(x[i], y[i]))
          << fusion::runlog::navColumns()[i] << " of row " << n << ": " << x[i] << " vs " << y[i];
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j)
        EXPECT_TRUE(sameBits(got.cov(i, j), got.cov(j, i)));
  }
  EXPECT_EQ(n, written.size());
  // Sigmas and covariance come from the estimate's P in nav::error_state order.
  const auto e = estimate(0, 1);
  const NavRecord rec = fusion::runlog::navRecord(e);
  EXPECT_EQ(rec.std(2), std::sqrt(e.P(2, 2)));
  EXPECT_EQ(rec.cov(3, 7), e.P(3, 7));
  EXPECT_EQ(rec.std_accel_bias_mps2(1), std::sqrt(e.P(13, 13)));
  fs::remove(a);
  fs::remove(b);
}

TEST(Runlog, ANavFileWithoutACovarianceColumnIsRefusedNamingIt) {
  const fs::path p = tmp("short.csv");
  std::ofstream(p)
      << "t_ns,lat_deg,lon_deg,alt_m,vel_n_mps,vel_e_mps,vel_d_mps,qw,qx,qy,qz\n1,0,0,0,"
         "0,0,0,1,0,0,0\n";
  try {
    NavReader r(p.string());
    FAIL() << "accepted";
  } catch (const fusion::sensorlog::LogFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("std_n_m"), std::string::npos) << e.what();
  }
  // A reader that needs only the trajectory takes it, the rest NaN.
  NavReader pose(p.string(), fusion::runlog::NavNeeds::kPose);
  NavRecord r;
  ASSERT_TRUE(pose.next(r));
  EXPECT_EQ(r.qw, 1.0);
  EXPECT_TRUE(std::isnan(r.std(0)) && std::isnan(r.cov(2, 5)) && std::isnan(r.accel_bias_mps2.z()));
  EXPECT_FALSE(pose.next(r));
  try {
    NavReader scoring(p.string(), fusion::runlog::NavNeeds::kScoring);
    FAIL() << "accepted without a covariance";
  } catch (const fusion::sensorlog::LogFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("cov_0_0"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

TEST(Runlog, TruthReadsBackAndInterpolatesBetweenRows) {
  const fs::path p = tmp("truth.csv");
  {
    fusion::runlog::TruthWriter w(p.string());
    for (int k = 0; k < 3; ++k) {
      TruthRecord t;
      t.t_ns = 1'000'000'000LL * k;
      t.pos = fusion::nav::wgs84::fromDegrees(47.0, 8.0 + 1e-4 * k, 400.0 + k);
      t.vel_ned_mps = Vec3(k, 0, -k);
      t.q_nb = Quat(Eigen::AngleAxisd(0.2 * k, Vec3::UnitZ()));
      t.euler.yaw = 0.2 * k;
      t.gyro_bias_radps = Vec3(1e-4, 0, 0);
      w.write(t);
    }
  }
  const auto truth = fusion::runlog::readTruth(p.string());
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_EQ(truth[2].pos.h_m, 402.0);
  TruthRecord mid;
  ASSERT_TRUE(fusion::runlog::truthAt(truth, 1'500'000'000, &mid));
  EXPECT_NEAR(mid.pos.h_m, 401.5, 1e-12);
  EXPECT_NEAR(mid.vel_ned_mps.x(), 1.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(mid.q_nb).angle(), 0.3, 1e-12);
  EXPECT_FALSE(fusion::runlog::truthAt(truth, 2'000'000'001, &mid));
  EXPECT_FALSE(fusion::runlog::truthAt(truth, -1, &mid));
  fs::remove(p);
}

}  // namespace
