// NavState <-> INS estimate, shared by the components that read or write NavState.
#include <cmath>
#include <vector>

#include "nav_state.hpp"

#include "wire_eigen.hpp"

namespace fusion::components {

using nav::Vec3;
constexpr double kDeg = nav::kDegToRad;

namespace {

// The wire's covariance: the N x N error-state covariance, row-major (msg::NavState and
// msg::FusionCommand both carry it so).
void writeCovariance(const nav::InsEkf::Cov& P, std::vector<double>& out) {
  constexpr int N = nav::InsEkf::N;
  out.resize(std::size_t(N) * N);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      out[static_cast<std::size_t>(r * N + c)] = P(r, c);
}

// The caller has checked the size.
void readCovariance(const std::vector<double>& in, nav::InsEkf::Cov& P) {
  constexpr int N = nav::InsEkf::N;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      P(r, c) = in[static_cast<std::size_t>(r * N + c)];
}

}  // namespace

void fillNavState(msg::NavState& m, int64_t t_ns, const std::string& id, uint32_t resets,
                  const nav::InsState& s, const Vec3& bg, const Vec3& ba, const nav::InsEkf::Cov& P,
                  uint32_t recentred) {
  m.header().stamp_ns(t_ns);
  m.header().frame_id("ned");
  m.estimator_id(id);
  m.reset_counter(resets);
  m.recentred_counter(recentred);
  m.lat_deg(s.pos.lat_rad / kDeg);
  m.lon_deg(s.pos.lon_rad / kDeg);
  m.alt_m(s.pos.h_m);
  m.velocity_ned_mps().x(s.v_n.x());
  m.velocity_ned_mps().y(s.v_n.y());
  m.velocity_ned_mps().z(s.v_n.z());
  m.q_nb().w(s.q_nb.w());
  m.q_nb().x(s.q_nb.x());
  m.q_nb().y(s.q_nb.y());
  m.q_nb().z(s.q_nb.z());
  m.gyro_bias_radps().x(bg.x());
  m.gyro_bias_radps().y(bg.y());
  m.gyro_bias_radps().z(bg.z());
  m.accel_bias_mps2().x(ba.x());
  m.accel_bias_mps2().y(ba.y());
  m.accel_bias_mps2().z(ba.z());
  m.status(0);
  m.state_dim(nav::InsEkf::N);
  writeCovariance(P, m.covariance());
}

bool readNavState(const msg::NavState& m, NavEstimate* e) {
  const int N = nav::InsEkf::N;
  if (m.status() != 0) return false;
  if (m.state_dim() != static_cast<uint32_t>(N) || m.covariance().size() != std::size_t(N) * N)
    return false;
  e->t_ns = m.header().stamp_ns();
  e->s.pos = nav::wgs84::fromDegrees(m.lat_deg(), m.lon_deg(), m.alt_m());
  e->s.v_n = vec(m.velocity_ned_mps());
  e->s.q_nb = nav::Quat(m.q_nb().w(), m.q_nb().x(), m.q_nb().y(), m.q_nb().z());
  if (std::abs(e->s.q_nb.norm() - 1.0) > 1e-6) return false;
  e->bg = vec(m.gyro_bias_radps());
  e->ba = vec(m.accel_bias_mps2());
  readCovariance(m.covariance(), e->P);
  return e->P.allFinite() && e->s.v_n.allFinite() && std::isfinite(e->s.pos.lat_rad);
}

void fillFusionReset(msg::FusionCommand& c, int64_t t_ns, uint32_t reset_counter,
                     const NavEstimate& f) {
  const int N = nav::InsEkf::N;
  c.header().stamp_ns(t_ns);
  c.target("");
  c.mode(1);
  c.beta(0);
  c.reset_counter(reset_counter);
  c.state_dim(static_cast<uint32_t>(N));
  c.state({f.s.pos.lat_rad * nav::kRadToDeg, f.s.pos.lon_rad * nav::kRadToDeg, f.s.pos.h_m,
           f.s.v_n.x(), f.s.v_n.y(), f.s.v_n.z(), f.s.q_nb.w(), f.s.q_nb.x(), f.s.q_nb.y(),
           f.s.q_nb.z(), f.bg.x(), f.bg.y(), f.bg.z(), f.ba.x(), f.ba.y(), f.ba.z()});
  writeCovariance(f.P, c.covariance());
}

void fillNoReset(msg::FusionCommand& c, int64_t t_ns, uint32_t reset_counter) {
  c.header().stamp_ns(t_ns);
  c.target("");
  c.mode(0);
  c.beta(0);
  c.reset_counter(reset_counter);
  c.state_dim(0);
  c.state().clear();
  c.covariance().clear();
}

std::string readFusionReset(const msg::FusionCommand& c, NavEstimate* e) {
  const int N = nav::InsEkf::N;
  if (c.mode() != 1) return "mode " + std::to_string(c.mode()) + " is not a reset (1)";
  if (c.state_dim() != static_cast<uint32_t>(N))
    return "state_dim " + std::to_string(c.state_dim()) + ", not the " + std::to_string(N) +
           " error states";
  if (c.state().size() != kResetStateSize)
    return std::to_string(c.state().size()) + " state values, not " +
           std::to_string(kResetStateSize);
  if (c.covariance().size() != std::size_t(N) * N)
    return std::to_string(c.covariance().size()) + " covariance values, not " + std::to_string(N) +
           "x" + std::to_string(N);
  const auto& x = c.state();
  for (double v : x)
    if (!std::isfinite(v)) return "a state value is not finite";
  const nav::Quat q(x[6], x[7], x[8], x[9]);
  if (std::abs(q.norm() - 1.0) > 1e-6) return "the attitude quaternion is not a unit one";
  e->t_ns = c.header().stamp_ns();
  e->s = nav::InsState{nav::wgs84::fromDegrees(x[0], x[1], x[2]), Vec3(x[3], x[4], x[5]),
                       q.normalized()};
  e->bg = Vec3(x[10], x[11], x[12]);
  e->ba = Vec3(x[13], x[14], x[15]);
  readCovariance(c.covariance(), e->P);
  if (!e->P.allFinite()) return "a covariance value is not finite";
  return "";
}

void fillNoEstimate(msg::NavState& m, int64_t t_ns, const std::string& id) {
  m.header().stamp_ns(t_ns);
  m.header().frame_id("ned");
  m.estimator_id(id);
  m.status(1);
  m.state_dim(0);
  m.covariance().clear();
}

}  // namespace fusion::components
