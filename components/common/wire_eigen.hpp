#pragma once
// Glue shared by components: wire vectors (the framework's and ROS 2's) and row-major 3x3
// covariances as Eigen types, and back.
#include <Eigen/Core>
#include <array>

#include "fusion/runtime/wire_types.hpp"

namespace fusion::components {

inline Eigen::Vector3d vec(const msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Eigen::Vector3d vec(const geometry_msgs::msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Eigen::Matrix3d mat(const std::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  return m;
}
inline std::array<double, 9> array9(const Eigen::Matrix3d& m) {
  std::array<double, 9> a{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      a[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  return a;
}

}  // namespace fusion::components
