// Golden test: the linear KF and the RTS smoother against the filtered and smoothed means and
// covariances of tests/data/kf_robot_pykalman (an independent MATLAB implementation, via
// pykalman). Indexing, from its SOURCES.md: start from x0, P_0 at t = 0; for t = 1..500 predict
// with A and the column b[:, t-1], then update with z[t] (z = C x + d + v).
#include <gtest/gtest.h>

#include "fusion/estimation/kalman.hpp"
#include "fusion/estimation/rts_smoother.hpp"
#include "test_data.hpp"

using namespace fusion::estimation;
using fusion::test::dataPath;

namespace {

struct Robot {
  std::map<std::string, MatX> m;
  std::vector<std::vector<double>> z, fm, fc, sm, sc;
};

const Robot& robot() {
  static const Robot r = [] {
    Robot d;
    d.m = fusion::test::readMatrixBlocks(dataPath("kf_robot_pykalman/robot_model.txt"));
    d.z = fusion::test::readCsvRows(dataPath("kf_robot_pykalman/robot_observations.csv"));
    d.fm = fusion::test::readCsvRows(dataPath("kf_robot_pykalman/robot_filtered_means.csv"));
    d.fc = fusion::test::readCsvRows(dataPath("kf_robot_pykalman/robot_filtered_covariances.csv"));
    d.sm = fusion::test::readCsvRows(dataPath("kf_robot_pykalman/robot_smoothed_means.csv"));
    d.sc = fusion::test::readCsvRows(dataPath("kf_robot_pykalman/robot_smoothed_covariances.csv"));
    return d;
  }();
  return r;
}

Vec<5> meanRow(const std::vector<double>& row) {
  Vec<5> v;
  for (int i = 0; i < 5; ++i)
    v(i) = row.at(1 + i);
  return v;
}
Mat<5, 5> covRow(const std::vector<double>& row) {
  Mat<5, 5> P;
  for (int i = 0; i < 25; ++i)
    P(i / 5, i % 5) = row.at(1 + i);
  return P;
}

// Largest absolute difference relative to max(1, |reference|).
template <typename A, typename B>
double relErr(const A& a, const B& ref) {
  return ((a - ref).array().abs() / ref.array().abs().max(1.0)).maxCoeff();
}

}  // namespace

class KfRobotGolden : public ::testing::Test {
 protected:
  void SetUp() override {
    const Robot& r = robot();
    ASSERT_EQ(r.z.size(), 500u);
    ASSERT_EQ(r.fm.size(), 501u);
    ASSERT_EQ(r.sc.size(), 501u);
    A = r.m.at("A");
    b = r.m.at("b");
    C = r.m.at("C");
    d = r.m.at("d");
    Q = r.m.at("Q");
    R = r.m.at("R");
    x0 = r.m.at("x0");
    P0 = r.m.at("P_0");
  }
  // Runs the forward pass, recording for the smoother; returns the filtered means/covariances.
  void forward(std::vector<Vec<5>>& xs, std::vector<Mat<5, 5>>& Ps, RtsSmoother* rts) {
    KalmanFilter<5> kf;
    ASSERT_EQ(kf.initialize(Vec<5>(x0), Mat<5, 5>(P0)), Status::kOk);
    xs = {kf.x()};
    Ps = {kf.P()};
    if (rts) {
      ASSERT_EQ(rts->recordFiltered(kf.x(), kf.P()), Status::kOk);
    }
    const Mat<2, 5> Cf = C;
    const Mat<2, 2> Rf = R;
    for (int t = 1; t <= 500; ++t) {
      ASSERT_EQ(kf.predict(Mat<5, 5>(A), Mat<5, 5>(Q), Vec<5>(b.col(t - 1))), Status::kOk);
      if (rts) {
        ASSERT_EQ(rts->recordPrediction(A, kf.x(), kf.P()), Status::kOk);
      }
      const auto& row = robot().z[t - 1];
      ASSERT_EQ(static_cast<int>(row[0]), t);
      const Vec<2> z = Vec<2>(row[1], row[2]) - Vec<2>(d);
      ASSERT_EQ(kf.update<2>(z, Cf, Rf), Status::kOk);
      if (rts) {
        ASSERT_EQ(rts->recordFiltered(kf.x(), kf.P()), Status::kOk);
      }
      xs.push_back(kf.x());
      Ps.push_back(kf.P());
    }
  }
  MatX A, b, C, d, Q, R, x0, P0;
};

TEST_F(KfRobotGolden, FilteredMeansAndCovariancesMatchReference) {
  std::vector<Vec<5>> xs;
  std::vector<Mat<5, 5>> Ps;
  forward(xs, Ps, nullptr);
  double worst_x = 0, worst_P = 0;
  for (int t = 0; t <= 500; ++t) {
    worst_x = std::max(worst_x, relErr(xs[t], meanRow(robot().fm[t])));
    worst_P = std::max(worst_P, relErr(Ps[t], covRow(robot().fc[t])));
  }
  EXPECT_LT(worst_x, 1e-9);
  EXPECT_LT(worst_P, 1e-9);
  RecordProperty("worst_filtered_mean_error", fusion::test::sci(worst_x));
  RecordProperty("worst_filtered_cov_error", fusion::test::sci(worst_P));
}

TEST_F(KfRobotGolden, RtsSmoothedMeansAndCovariancesMatchReference) {
  std::vector<Vec<5>> xs;
  std::vector<Mat<5, 5>> Ps;
  RtsSmoother rts;
  forward(xs, Ps, &rts);
  const auto s = rts.smooth();
  ASSERT_EQ(s.status, Status::kOk);
  ASSERT_EQ(s.x.size(), 501u);
  double worst_x = 0, worst_P = 0;
  for (int t = 0; t <= 500; ++t) {
    worst_x = std::max(worst_x, relErr(s.x[t], meanRow(robot().sm[t])));
    worst_P = std::max(worst_P, relErr(s.P[t], covRow(robot().sc[t])));
  }
  EXPECT_LT(worst_x, 1e-9);
  EXPECT_LT(worst_P, 1e-9);
  RecordProperty("worst_smoothed_mean_error", fusion::test::sci(worst_x));
  RecordProperty("worst_smoothed_cov_error", fusion::test::sci(worst_P));
  // Smoothing never increases the variance.
  for (int t = 0; t <= 500; ++t)
    EXPECT_LE(s.P[t].trace(), Ps[t].trace() + 1e-12) << "t = " << t;
}

TEST(RtsSmoother, ProtocolErrorsAreReported) {
  RtsSmoother rts;
  EXPECT_EQ(rts.smooth().status, Status::kOutOfOrder);
  EXPECT_EQ(rts.recordPrediction(MatX::Identity(1, 1), VecX::Zero(1), MatX::Identity(1, 1)),
            Status::kOutOfOrder);
  ASSERT_EQ(rts.recordFiltered(VecX::Zero(1), MatX::Identity(1, 1)), Status::kOk);
  EXPECT_EQ(rts.recordFiltered(VecX::Zero(1), MatX::Identity(1, 1)), Status::kOutOfOrder);
  EXPECT_EQ(rts.recordPrediction(MatX::Identity(2, 2), VecX::Zero(1), MatX::Identity(1, 1)),
            Status::kDimensionMismatch);
  ASSERT_EQ(rts.recordPrediction(MatX::Identity(1, 1), VecX::Zero(1), MatX::Identity(1, 1)),
            Status::kOk);
  EXPECT_EQ(rts.smooth().status, Status::kOutOfOrder);  // must end with a filtered step
  EXPECT_EQ(rts.recordFiltered(VecX::Constant(1, NAN), MatX::Identity(1, 1)), Status::kNonFinite);
}
