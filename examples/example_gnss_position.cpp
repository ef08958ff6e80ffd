// The seed's non-linear example: receiver position and clock bias (x, y, z, d) from
// pseudoranges P^k = |X^k - x| + d + v, solved by Gauss-Newton iterated least squares on one
// epoch, and by an EKF over many epochs. Satellites are simulated on 26,560 km orbits above a
// receiver at GEONET station 0759 (Japan).
#include <cmath>

#include <cstdio>
#include <random>
#include <vector>
#include "example_check.hpp"

#include "fusion/estimation/consistency.hpp"
#include "fusion/estimation/kalman.hpp"
#include "fusion/estimation/least_squares.hpp"
#include "fusion/nav/wgs84.hpp"

using namespace fusion::estimation;
using namespace fusion::nav;

namespace {

constexpr double kSigma_m = 3.0;  // pseudorange noise

// Satellites at 26,560 km radius in directions of the given elevation/azimuth from the receiver.
std::vector<Vec3> satellites(const wgs84::Geodetic& rx) {
  const Vec3 r_rx = wgs84::geodeticToEcef(rx);
  const Mat3 C_en = wgs84::nedFromEcefRotation(rx.lat_rad, rx.lon_rad).transpose();
  const double el_az_deg[][2] = {{75, 20},  {42, 110}, {30, 200}, {55, 290},
                                 {18, 350}, {25, 60},  {35, 160}, {15, 250}};
  std::vector<Vec3> out;
  for (const auto& ea : el_az_deg) {
    const double el = ea[0] * kDegToRad, az = ea[1] * kDegToRad;
    const Vec3 u_e =
        C_en * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el));
    // Distance along u so that |r_rx + s u| = 26,560 km.
    const double R = 26560e3, b = r_rx.dot(u_e), c = r_rx.squaredNorm() - R * R;
    out.push_back(r_rx + (-b + std::sqrt(b * b - c)) * u_e);
  }
  return out;
}

VecX predictedRanges(const Vec<4>& x, const std::vector<Vec3>& sats) {
  VecX h(sats.size());
  for (std::size_t k = 0; k < sats.size(); ++k)
    h(k) = (sats[k] - x.head<3>()).norm() + x(3);
  return h;
}

MatX rangeJacobian(const Vec<4>& x, const std::vector<Vec3>& sats) {
  MatX H(sats.size(), 4);
  for (std::size_t k = 0; k < sats.size(); ++k) {
    const Vec3 los = (x.head<3>() - sats[k]).normalized();
    H.row(k) << los.transpose(), 1.0;
  }
  return H;
}

}  // namespace

int main() {
  fusion::examples::Checks check;
  const wgs84::Geodetic station = wgs84::fromDegrees(35.160865960, 139.613843021, 68.382);
  const Vec3 r_true = wgs84::geodeticToEcef(station);
  const double d_true = 85000.0;  // receiver clock bias c*tau, m
  const auto sats = satellites(station);
  std::mt19937_64 rng(759);
  std::normal_distribution<double> g(0, 1);
  auto measure = [&](double d) {
    Vec<4> truth;
    truth << r_true, d;
    VecX z = predictedRanges(truth, sats);
    for (Eigen::Index k = 0; k < z.size(); ++k)
      z(k) += kSigma_m * g(rng);
    return z;
  };

  std::printf("GNSS position and clock bias from %zu pseudoranges (sigma %.1f m)\n", sats.size(),
              kSigma_m);
  // Gauss-Newton from the Earth's centre: each step solves H dx = z - h(x) by least squares.
  const VecX z0 = measure(d_true);
  Vec<4> x = Vec<4>::Zero();
  LeastSquaresResult step;
  int it = 0;
  for (; it < 20; ++it) {
    step = solveWeightedLeastSquares(rangeJacobian(x, sats), z0 - predictedRanges(x, sats),
                                     MatX::Identity(z0.size(), z0.size()) * kSigma_m * kSigma_m);
    if (!ok(step.status)) break;
    x += step.x;
    std::printf("  Gauss-Newton iteration %d: |dx| = %.3e m\n", it + 1, step.x.norm());
    if (step.x.norm() < 1e-4) break;
  }
  check(ok(step.status) && it < 10, "Gauss-Newton converges within 10 iterations");
  const Vec3 ned = wgs84::ecefToNed(x.head<3>(), station);
  const Mat3 C = wgs84::nedFromEcefRotation(station.lat_rad, station.lon_rad);
  const Mat3 P_ned = C * step.P.topLeftCorner<3, 3>() * C.transpose();
  std::printf(
      "  single epoch: error N %.2f E %.2f D %.2f m, clock %.2f m; "
      "sigma N %.2f E %.2f D %.2f m; PDOP %.2f\n",
      ned.x(), ned.y(), ned.z(), x(3) - d_true, std::sqrt(P_ned(0, 0)), std::sqrt(P_ned(1, 1)),
      std::sqrt(P_ned(2, 2)), std::sqrt(step.P.topLeftCorner<3, 3>().trace()) / kSigma_m);
  Vec<4> truth;
  truth << r_true, d_true;
  double nees_gn = 0;
  check(ok(nees(x, truth, Mat<4, 4>(step.P), nees_gn)) && nees_gn < chiSquareQuantile(0.999, 4),
        "Gauss-Newton error consistent with its covariance (NEES < 99.9 % quantile)");

  // EKF over 120 epochs: static position, clock bias as a random walk (Q_d = 1 m^2 per epoch).
  ExtendedKalmanFilter<4> ekf;
  Vec<4> x0 = truth + Vec<4>(5000, -3000, 4000, -80000);  // a rough initial guess
  ekf.initialize(x0, Vec<4>(1e4 * 1e4, 1e4 * 1e4, 1e4 * 1e4, 1e5 * 1e5).asDiagonal());
  const Mat<4, 4> Qd = Vec<4>(0, 0, 0, 1.0).asDiagonal();
  double d = d_true;
  const int epochs = 120;
  double nis_sum = 0;
  for (int k = 0; k < epochs; ++k) {
    d += g(rng);
    const VecX z = measure(d);
    ekf.predict([](const Vec<4>& s) { return s; },
                [](const Vec<4>&) { return Mat<4, 4>::Identity(); }, Qd);
    UpdateReport<Eigen::Dynamic> rep;
    const Mat<Eigen::Dynamic, 4> H = rangeJacobian(ekf.x(), sats);
    const Status s = ekf.updateWithInnovation<Eigen::Dynamic>(
        VecX(z - predictedRanges(ekf.x(), sats)), H,
        MatX(MatX::Identity(z.size(), z.size()) * kSigma_m * kSigma_m), &rep);
    check(ok(s), "EKF update accepted");
    if (k >= 10) nis_sum += rep.nis;
  }
  truth(3) = d;
  const Vec3 ekf_ned = wgs84::ecefToNed(ekf.x().head<3>(), station);
  std::printf(
      "  EKF after %d epochs: error N %.2f E %.2f D %.2f m (|e| %.2f m), sigma_3D %.2f m,"
      " mean NIS %.2f (dof %zu)\n",
      epochs, ekf_ned.x(), ekf_ned.y(), ekf_ned.z(), ekf_ned.norm(),
      std::sqrt(ekf.P().topLeftCorner<3, 3>().trace()), nis_sum / (epochs - 10), sats.size());
  double nees_ekf = 0;
  check(ok(nees(ekf.x(), truth, ekf.P(), nees_ekf)) && nees_ekf < chiSquareQuantile(0.999, 4),
        "EKF error consistent with its covariance");
  check(ekf_ned.norm() < ned.norm() || ekf_ned.norm() < 1.0, "EKF improves on one epoch");
  return check.finish();
}
