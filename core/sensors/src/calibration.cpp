#include "fusion/sensors/calibration.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "fusion/estimation/least_squares.hpp"

namespace fusion::sensors {

using estimation::MatX;
using estimation::Status;
using estimation::VecX;

namespace {

const char* kAxis[3] = {"x", "y", "z"};

Status fail(std::string* why, Status s, const std::string& text) {
  if (why) *why = text;
  return s;
}

}  // namespace

TriadErrors TriadFit::errors() const {
  TriadErrors e;
  e.scale_factor_error = S.diagonal() - Vec3::Ones();
  e.d_xy = S(0, 1);
  e.d_xz = S(0, 2);
  e.d_yx = S(1, 0);
  e.d_yz = S(1, 2);
  e.d_zx = S(2, 0);
  e.d_zy = S(2, 1);
  e.bias = bias;
  return e;
}

Status fitTriad(const TriadSamples& in, bool with_temperature, double t_ref, TriadFit* out,
                std::string* why) {
  const long n = static_cast<long>(in.raw.size());
  const int unknowns = with_temperature ? 5 : 4;
  if (static_cast<long>(in.truth.size()) != n ||
      (with_temperature && static_cast<long>(in.temperature_c.size()) != n))
    return fail(why, Status::kDimensionMismatch, "raw, truth and temperature differ in length");
  if (n < 3 * unknowns)
    return fail(why, Status::kDimensionMismatch,
                std::to_string(n) + " samples: at least " + std::to_string(3 * unknowns) +
                    " needed (a log too short)");
  for (long i = 0; i < n; ++i)
    if (!in.raw[i].allFinite() || !in.truth[i].allFinite() ||
        (with_temperature && !std::isfinite(in.temperature_c[i])))
      return fail(why, Status::kNonFinite, "sample " + std::to_string(i) + " is not finite");
  // Excitation: the truth must vary along every axis (else that column of S is undetermined)
  // and, for a_T, the temperature must vary.
  Vec3 tmin = in.truth[0], tmax = in.truth[0];
  double scale = 0;
  for (const auto& t : in.truth) {
    tmin = tmin.cwiseMin(t);
    tmax = tmax.cwiseMax(t);
    scale = std::max(scale, t.cwiseAbs().maxCoeff());
  }
  for (int a = 0; a < 3; ++a)
    if (!(tmax[a] - tmin[a] > 0.05 * scale))
      return fail(why, Status::kRankDeficient,
                  std::string("the manoeuvre does not excite the ") + kAxis[a] +
                      " axis (its true value spans " + std::to_string(tmax[a] - tmin[a]) +
                      "): rates or positions must span all three axes, both signs");
  if (with_temperature) {
    double lo = in.temperature_c[0], hi = lo;
    for (double t : in.temperature_c) {
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (!(hi - lo >= 1.0))
      return fail(why, Status::kRankDeficient,
                  "the temperature spans " + std::to_string(hi - lo) +
                      " degC: a temperature coefficient needs a sweep of at least 1 degC");
  }
  MatX H(n, unknowns);
  for (long i = 0; i < n; ++i) {
    H.block<1, 3>(i, 0) = in.raw[i].transpose();
    H(i, 3) = -1.0;
    if (with_temperature) H(i, 4) = -(in.temperature_c[i] - t_ref);
  }
  TriadFit f;
  f.with_temperature = with_temperature;
  f.reference_temperature_c = t_ref;
  f.samples = n;
  for (int k = 0; k < 3; ++k) {
    VecX z(n);
    for (long i = 0; i < n; ++i)
      z(i) = in.truth[i][k];
    const auto r = estimation::solveLeastSquares(H, z);
    if (r.status != Status::kOk)
      return fail(why, r.status,
                  std::string("axis ") + kAxis[k] + ": the samples do not determine S, beta" +
                      (with_temperature ? " and a_T" : "") + " (" + estimation::toString(r.status) +
                      ")");
    const double s0 = r.sigma0_squared();
    f.S.row(k) = r.x.head<3>().transpose();
    f.bias[k] = r.x(3);
    for (int j = 0; j < 3; ++j)
      f.S_std(k, j) = std::sqrt(r.P(j, j) * s0);
    f.bias_std[k] = std::sqrt(r.P(3, 3) * s0);
    if (with_temperature) {
      f.temperature_coefficient[k] = r.x(4);
      f.temperature_coefficient_std[k] = std::sqrt(r.P(4, 4) * s0);
    }
    f.residual_rms[k] = std::sqrt(r.residuals.squaredNorm() / static_cast<double>(n));
    f.residual_max[k] = r.residuals.cwiseAbs().maxCoeff();
  }
  *out = f;
  return Status::kOk;
}

namespace {

// The quadric p (9: a b c d e f g h i of a x^2 + b y^2 + c z^2 + 2d xy + 2e xz + 2f yz + 2g x +
// 2h y + 2i z = 1) -> S (symmetric), beta = S c. False when it is not an ellipsoid.
bool ellipsoidFromQuadric(const VecX& p, double field, Mat3* S, Vec3* beta, Vec3* center) {
  Mat3 M;
  M << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
  const Vec3 g(p(6), p(7), p(8));
  Eigen::LDLT<Mat3> ldlt(M);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  const Vec3 c = -ldlt.solve(g);
  const double k = 1.0 + c.dot(M * c);
  if (!(k > 0)) return false;
  Eigen::SelfAdjointEigenSolver<Mat3> es(M / k);
  if (es.info() != Eigen::Success || !(es.eigenvalues().minCoeff() > 0)) return false;
  const Mat3 root =
      es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
  *S = field * root;
  *beta = *S * c;
  *center = c;
  return true;
}

}  // namespace

Status fitEllipsoid(const std::vector<Vec3>& m, double field, EllipsoidFit* out, std::string* why,
                    double min_coverage) {
  const long n = static_cast<long>(m.size());
  if (n < 30)
    return fail(
        why, Status::kDimensionMismatch,
        std::to_string(n) + " samples: an ellipsoid fit needs at least 30 (a log too short)");
  if (!(field > 0) || !std::isfinite(field))
    return fail(why, Status::kNonFinite, "the field magnitude must be > 0");
  Vec3 mean = Vec3::Zero();
  for (long i = 0; i < n; ++i) {
    if (!m[i].allFinite())
      return fail(why, Status::kNonFinite, "sample " + std::to_string(i) + " is not finite");
    mean += m[i] / static_cast<double>(n);
  }
  // Coverage: the scatter of the directions from the mean (a sphere's samples: 1/3 each).
  Mat3 scatter = Mat3::Zero();
  for (const auto& v : m) {
    const Vec3 d = v - mean;
    if (d.norm() > 0)
      scatter += d.normalized() * d.normalized().transpose() / static_cast<double>(n);
  }
  Eigen::SelfAdjointEigenSolver<Mat3> sc(scatter);
  const double cover = sc.eigenvalues()(0);
  if (!(cover >= min_coverage)) {
    const Vec3 v = sc.eigenvectors().col(0);
    return fail(why, Status::kRankDeficient,
                "the samples cover too few orientations (spread " + std::to_string(cover) + " < " +
                    std::to_string(min_coverage) + " along sensor direction [" +
                    std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " +
                    std::to_string(v.z()) + "]): rotate the sensor about every axis");
  }
  // The quadric, centred and scaled for conditioning: u = (m - mean) / s.
  double s = 0;
  for (const auto& v : m)
    s = std::max(s, (v - mean).cwiseAbs().maxCoeff());
  MatX H(n, 9);
  VecX z = VecX::Ones(n);
  for (long i = 0; i < n; ++i) {
    const Vec3 u = (m[i] - mean) / s;
    H.row(i) << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2 * u.x() * u.y(), 2 * u.x() * u.z(),
        2 * u.y() * u.z(), 2 * u.x(), 2 * u.y(), 2 * u.z();
  }
  const auto r = estimation::solveLeastSquares(H, z);
  if (r.status != Status::kOk)
    return fail(why, r.status,
                std::string("the samples do not determine an ellipsoid (") +
                    estimation::toString(r.status) + ")");
  // In the scaled coordinates; back to raw units: m = mean + s u.
  auto toRaw = [&](const VecX& p, Mat3* S, Vec3* beta, Vec3* c) {
    Vec3 cu;
    if (!ellipsoidFromQuadric(p, field, S, beta, &cu)) return false;
    *S /= s;             // S_raw (m - c_raw) = S_u (u - c_u) with u = (m - mean) / s
    *c = mean + s * cu;  // c_raw
    *beta = *S * *c;
    return true;
  };
  EllipsoidFit f;
  if (!toRaw(r.x, &f.S, &f.bias, &f.center))
    return fail(why, Status::kRankDeficient,
                "the samples do not lie on an ellipsoid (a degenerate fit): rotate the sensor "
                "through all orientations, away from magnetic disturbances");
  // Delta method: Cov(S, beta) = J Cov(p) J' with J by central differences.
  const MatX Pp = r.P * r.sigma0_squared();
  Eigen::Matrix<double, 12, 9> J;
  for (int j = 0; j < 9; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(r.x(j)));
    VecX a = r.x, b = r.x;
    a(j) += h;
    b(j) -= h;
    Mat3 Sa, Sb;
    Vec3 ba, bb, ca, cb;
    if (!toRaw(a, &Sa, &ba, &ca) || !toRaw(b, &Sb, &bb, &cb))
      return fail(why, Status::kRankDeficient, "the ellipsoid fit is at a degenerate point");
    Eigen::Matrix<double, 12, 1> d;
    const Mat3 dS = Sa - Sb;
    d << Eigen::Map<const Eigen::Matrix<double, 9, 1>>(dS.data()), ba - bb;
    J.col(j) = d / (2 * h);
  }
  const Eigen::Matrix<double, 12, 12> C = J * Pp * J.transpose();
  for (int i = 0; i < 9; ++i)
    f.S_std(i % 3, i / 3) = std::sqrt(std::max(0.0, C(i, i)));
  for (int i = 0; i < 3; ++i)
    f.bias_std(i) = std::sqrt(std::max(0.0, C(9 + i, 9 + i)));
  double se = 0;
  for (const auto& v : m) {
    const double e = (f.S * v - f.bias).norm() - field;
    se += e * e;
    f.residual_max = std::max(f.residual_max, std::abs(e));
  }
  f.residual_rms = std::sqrt(se / static_cast<double>(n));
  f.field_norm = field;
  f.min_coverage = cover;
  f.samples = n;
  *out = f;
  return Status::kOk;
}

}  // namespace fusion::sensors
