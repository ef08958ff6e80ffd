// NavState <-> INS estimate, shared by the components that read or write NavState.
#include <cmath>

#include "nav_state.hpp"

#include "wire_eigen.hpp"

namespace fusion::components {

using nav::Vec3;
constexpr double kDeg = nav::kDegToRad;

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
  m.covariance().resize(nav::InsEkf::N * nav::InsEkf::N);
  for (int r = 0; r < nav::InsEkf::N; ++r)
    for (int c = 0; c < nav::InsEkf::N; ++c)
      m.covariance()[static_cast<std::size_t>(r * nav::InsEkf::N + c)] = P(r, c);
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
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      e->P(r, c) = m.covariance()[static_cast<std::size_t>(r * N + c)];
  return e->P.allFinite() && e->s.v_n.allFinite() && std::isfinite(e->s.pos.lat_rad);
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
