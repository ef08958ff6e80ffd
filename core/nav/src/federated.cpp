#include "fusion/nav/federated.hpp"

#include <Eigen/Cholesky>

namespace fusion::nav {
namespace {
constexpr int kPos = error_state::kPosition, kVel = error_state::kVelocity,
              kAtt = error_state::kAttitude, kBg = error_state::kGyroBias,
              kBa = error_state::kAccelBias, kNav = error_state::kNavStates;
}  // namespace

ErrorVector errorDifference(const NavEstimate& a, const NavEstimate& ref) {
  ErrorVector d;
  d.segment<3>(kPos) = wgs84::geodeticToNed(a.s.pos, ref.s.pos);
  d.segment<3>(kVel) = a.s.v_n - ref.s.v_n;
  d.segment<3>(kAtt) = rotationVectorFromQuaternion(a.s.q_nb * ref.s.q_nb.conjugate());
  d.segment<3>(kBg) = a.bg - ref.bg;
  d.segment<3>(kBa) = a.ba - ref.ba;
  return d;
}

NavEstimate applyError(const NavEstimate& ref, const ErrorVector& d) {
  NavEstimate e = ref;
  e.s.pos = wgs84::nedToGeodetic(d.segment<3>(kPos), ref.s.pos);
  e.s.v_n = ref.s.v_n + d.segment<3>(kVel);
  e.s.q_nb = (quaternionFromRotationVector(d.segment<3>(kAtt)) * ref.s.q_nb).normalized();
  e.bg = ref.bg + d.segment<3>(kBg);
  e.ba = ref.ba + d.segment<3>(kBa);
  return e;
}

Status fuseEstimates(const std::vector<const NavEstimate*>& in, NavEstimate* out) {
  using Cov = InsEkf::Cov;
  if (in.empty()) return Status::kDimensionMismatch;
  const NavEstimate& ref = *in[0];
  Cov Y = Cov::Zero();
  ErrorVector y = ErrorVector::Zero();
  for (const NavEstimate* e : in) {
    if (!e->P.allFinite()) return Status::kNonFinite;
    Eigen::LLT<Cov> llt(e->P);
    if (llt.info() != Eigen::Success) return Status::kNotPositiveDefinite;
    const Cov Pinv = llt.solve(Cov::Identity());
    Y += Pinv;
    y += Pinv * errorDifference(*e, ref);
  }
  Eigen::LLT<Cov> yl(Y);
  if (yl.info() != Eigen::Success) return Status::kNotPositiveDefinite;
  Cov Pf = yl.solve(Cov::Identity());
  Pf = 0.5 * (Pf + Pf.transpose());
  *out = applyError(ref, Pf * y);
  out->P = Pf;
  out->t_ns = ref.t_ns;
  return Status::kOk;
}

double consistencyStatistic(const NavEstimate& local, const NavEstimate& fused) {
  const Vec<kNav> d = errorDifference(local, fused).head<kNav>();
  const Mat<kNav, kNav> P = local.P.topLeftCorner<kNav, kNav>();
  return d.dot(P.ldlt().solve(d));
}

}  // namespace fusion::nav
