#pragma once
// NavState <-> INS state and covariance, shared by the components that read or write NavState
// (filters, nav_now): the library fusion_component_common.
#include <cstddef>
#include <string>

#include "fusion/nav/federated.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components {

void fillNavState(msg::NavState& m, int64_t t_ns, const std::string& id, uint32_t resets,
                  const nav::InsState& s, const nav::Vec3& bg, const nav::Vec3& ba,
                  const nav::InsEkf::Cov& P, uint32_t recentred = 0);

/// A "no estimate at t_ns" marker (status 1): a filter that is not aligned yet still publishes on
/// its grid, so that the master knows from the stream alone that no estimate comes for t_ns.
void fillNoEstimate(msg::NavState& m, int64_t t_ns, const std::string& id);

using nav::NavEstimate;
/// False when the message is not a 15-state estimate with a finite covariance (a marker,
/// status 1, is not an estimate: check status first).
bool readNavState(const msg::NavState& m, NavEstimate* out);

/// FusionCommand, the master's reset of its locals (idl/fusion_msgs.idl), is written and read only
/// here, so that both ends agree on its layout:
///   state       kResetStateSize = 16 values: lat_deg, lon_deg, h_m (WGS-84), v_N, v_E, v_D (m/s),
///               q_nb w, x, y, z (body to NED), gyro bias x, y, z (rad/s), accel bias x, y, z
///               (m/s^2)
///   state_dim   the error-state dimension, nav::InsEkf::N = 15
///   covariance  state_dim x state_dim, row-major, in the error-state order of core/nav/ins_ekf.hpp
///               (nav::kPosition, kVelocity, kAttitude, kGyroBias, kAccelBias)
///   mode        1: reset to this estimate at header.stamp_ns; 0: no reset at that grid time
///               (state and covariance empty, state_dim 0)
inline constexpr std::size_t kResetStateSize = 16;
/// A reset at t_ns (the grid time it was computed for) to `fused`.
void fillFusionReset(msg::FusionCommand& c, int64_t t_ns, uint32_t reset_counter,
                     const NavEstimate& fused);
void fillNoReset(msg::FusionCommand& c, int64_t t_ns, uint32_t reset_counter);
/// "" and *out filled when c is a well-formed reset (mode 1); else what is wrong with it, for the
/// receiver's warning (sizes against the layout above, a non-finite value, a quaternion that is
/// not a unit one).
std::string readFusionReset(const msg::FusionCommand& c, NavEstimate* out);

}  // namespace fusion::components
