// fusion::runlog owns the run folder's files (nav_<estimator>.csv, truth.csv, health_*.csv,
// faults.csv, smoother_*.bin): what its writers write its readers read back bit for bit (NaN
// where nothing was published), the bytes do not depend on anything but the records, and a file
// that lacks a column or is malformed is refused naming the file, the line and the column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fusion/runlog/faults.hpp"
#include "fusion/runlog/health.hpp"
#include "fusion/runlog/nav.hpp"
#include "fusion/runlog/smoother.hpp"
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

TEST(Runlog, HealthReadsBackExactlyAndItsLastRowIsTheRunsTotals) {
  const fs::path p = tmp("health.csv");
  std::vector<fusion::runlog::HealthRecord> written;
  for (int k = 0; k < 4; ++k) {
    fusion::runlog::HealthRecord r;
    r.t_ns = 1'000'000'000LL * k + 7;
    r.status = k == 2 ? 1 : 0;
    r.nis = k == 0 ? NAN : 1.0 / 3 + k;
    r.nis_dof = 3;
    r.last_accepted = k != 2;
    r.accepted = 10 * k;
    r.rejected = k / 2;
    r.isolated = 0;
    r.cpu_s = 0.001 * k / 7;
    written.push_back(r);
  }
  {
    fusion::runlog::HealthWriter w(p.string());
    for (const auto& r : written)
      w.write(r);
  }
  const auto back = fusion::runlog::readHealth(p.string());
  ASSERT_EQ(back.size(), written.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].t_ns, written[i].t_ns);
    EXPECT_EQ(back[i].status, written[i].status);
    EXPECT_TRUE(sameBits(back[i].nis, written[i].nis)) << i;
    EXPECT_EQ(back[i].last_accepted, written[i].last_accepted);
    EXPECT_EQ(back[i].accepted, written[i].accepted);
    EXPECT_EQ(back[i].rejected, written[i].rejected);
    EXPECT_EQ(back[i].cpu_s, written[i].cpu_s);
  }
  const auto last = fusion::runlog::lastHealth(p.string());
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->accepted, 30);
  EXPECT_EQ(bytes(p).substr(0, bytes(p).find('\n')),
            "t_ns,status,nis,nis_dof,last_accepted,accepted,rejected,isolated,cpu_s");

  // Only a header: no last row. A column missing: refused, naming it.
  std::ofstream(p) << "t_ns,status,nis,nis_dof,last_accepted,accepted,rejected,isolated\n";
  EXPECT_FALSE(fusion::runlog::lastHealth(p.string()).has_value());  // cpu_s is optional
  std::ofstream(p) << "t_ns,status,nis,nis_dof,last_accepted,accepted,isolated,cpu_s\n1,0,0,0,"
                      "1,2,0,0\n";
  try {
    (void)fusion::runlog::readHealth(p.string());
    FAIL() << "accepted without 'rejected'";
  } catch (const fusion::sensorlog::LogFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("rejected"), std::string::npos) << e.what();
  }
  fs::remove(p);
}

TEST(Runlog, FaultsAreSortedWrittenAsTextAndReadBackWithTheirDetail) {
  const fs::path p = tmp("faults.csv");
  fusion::runlog::writeFaults(
      p.string(), {{30'000'000'000, 40'000'000'000, "gnss", "outage", ""},
                   {10'000'000'000, 10'000'000'000, "gnss", "jump", "offset_ned_m=5, 0, -1"},
                   {20'000'000'000, 25'000'000'000, "imu", "outage", ""}});
  EXPECT_EQ(bytes(p),
            "t_ns,end_ns,sensor,kind,detail\n"
            "10000000000,10000000000,gnss,jump,offset_ned_m=5, 0, -1\n"
            "20000000000,25000000000,imu,outage,\n"
            "30000000000,40000000000,gnss,outage,\n");
  const auto f = fusion::runlog::readFaults(p.string());
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].detail, "offset_ned_m=5, 0, -1");  // the rest of the line, commas and all
  EXPECT_EQ(f[1].sensor, "imu");
  EXPECT_EQ(f[2].end_ns, 40'000'000'000);
  EXPECT_EQ(f[2].detail, "");

  // What the reader refuses, each naming the line and the column.
  auto refused = [&](const std::string& text) {
    std::ofstream(p) << text;
    try {
      (void)fusion::runlog::readFaults(p.string());
    } catch (const fusion::sensorlog::LogFormatError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string h = "t_ns,end_ns,sensor,kind,detail\n";
  EXPECT_NE(refused(h + "1,2,gnss,outage,\n5x,6,gnss,outage,\n").find(":3: column 1 't_ns'"),
            std::string::npos)
      << refused(h + "1,2,gnss,outage,\n5x,6,gnss,outage,\n");
  EXPECT_NE(refused(h + "1,2,gnss\n").find("expected 5 fields"), std::string::npos);
  EXPECT_NE(refused(h + "5,2,gnss,outage,\n").find("ends before it starts"), std::string::npos);
  EXPECT_NE(refused(h + "5,6,gnss,outage,\n1,2,gnss,outage,\n").find("backwards"),
            std::string::npos);
  EXPECT_NE(refused("t_ns,sensor\n").find("header must be"), std::string::npos);
  // And the writer refuses what would not read back.
  EXPECT_THROW(fusion::runlog::writeFaults(p.string(), {{1, 2, "gnss", "out,age", ""}}),
               std::invalid_argument);
  EXPECT_THROW(fusion::runlog::writeFaults(p.string(), {{1, 2, "gnss", "outage", "a\nb"}}),
               std::invalid_argument);
  EXPECT_THROW(fusion::runlog::writeFaults(p.string(), {{3, 2, "gnss", "outage", ""}}),
               std::invalid_argument);
  fs::remove(p);
}

TEST(Runlog, SmootherRecordsReadBackBitForBitFromTheirFile) {
  const fs::path p = tmp("rts") / "smoother_x.bin";  // the folder is created
  std::vector<fusion::nav::SmootherRecord> in(3);
  for (int k = 0; k < 3; ++k) {
    in[k].prior = estimate(100'000'000LL * k, k);
    in[k].posterior = estimate(100'000'000LL * k, k + 0.5);
    in[k].phi = fusion::nav::InsEkf::Cov::Identity() * (1 + k / 3.0);
    in[k].output = k != 1;
  }
  {
    fusion::runlog::SmootherWriter w(p.string());
    for (const auto& r : in)
      w.write(r);
  }
  const auto out = fusion::runlog::readSmootherRecords(p.string());
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(out[k].output, in[k].output);
    EXPECT_EQ(out[k].posterior.t_ns, in[k].posterior.t_ns);
    EXPECT_TRUE(out[k].posterior.P == in[k].posterior.P);
    EXPECT_TRUE(out[k].prior.s.v_n == in[k].prior.s.v_n);
    EXPECT_TRUE(out[k].prior.bg == in[k].prior.bg);
    EXPECT_TRUE(out[k].phi == in[k].phi);
  }
  const std::string b = bytes(p);
  EXPECT_EQ(b.substr(0, std::strlen(fusion::runlog::kSmootherMagic)),
            fusion::runlog::kSmootherMagic);
  try {
    (void)fusion::runlog::readSmootherRecords((tmp("rts") / "none.bin").string());
    FAIL() << "opened a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("none.bin"), std::string::npos) << e.what();
  }
  fs::remove_all(tmp("rts"));
}

}  // namespace
