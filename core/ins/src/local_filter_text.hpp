#pragma once
// What the local filter's files (core/ins/src/local_filter*.cpp, aid_*.cpp) share for their
// messages: numbers and times as text.
#include <cstdint>
#include <sstream>
#include <string>

#include "fusion/nav/rotation.hpp"

namespace fusion::ins::local_filter_text {

inline constexpr double kDeg = nav::kDegToRad;

template <typename... A>
std::string str(const A&... a) {
  std::ostringstream os;
  (os << ... << a);
  return os.str();
}
inline std::string seconds(int64_t t_ns) {
  return std::to_string(static_cast<double>(t_ns) * 1e-9);
}

}  // namespace fusion::ins::local_filter_text
