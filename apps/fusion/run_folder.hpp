#pragma once
// Reading a run folder's truth (shared by `fusion evaluate` and `fusion report`).
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "fusion/nav/rotation.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/sensorlog/csv.hpp"

namespace fusion::app {

struct Truth {
  int64_t t;
  nav::wgs84::Geodetic pos;
  nav::Vec3 v;
  nav::Quat q;
};

inline std::vector<Truth> readTruth(const std::filesystem::path& p) {
  sensorlog::CsvReader r(p.string(), {"lat_deg", "lon_deg", "alt_m", "vel_n_mps", "vel_e_mps",
                                      "vel_d_mps", "qw", "qx", "qy", "qz"});
  std::vector<Truth> out;
  sensorlog::Row row;
  while (r.next(row)) {
    const auto& v = row.values;
    out.push_back({row.t_ns, nav::wgs84::fromDegrees(v[0], v[1], v[2]), nav::Vec3(v[3], v[4], v[5]),
                   nav::Quat(v[6], v[7], v[8], v[9]).normalized()});
  }
  if (out.size() < 2) throw std::runtime_error(p.string() + ": fewer than two truth samples");
  return out;
}

// Truth at t by linear interpolation (slerp for attitude); false outside the truth's span.
inline bool truthAt(const std::vector<Truth>& tr, int64_t t, Truth* out) {
  auto it =
      std::lower_bound(tr.begin(), tr.end(), t, [](const Truth& a, int64_t x) { return a.t < x; });
  if (it == tr.end()) return false;
  if (it->t == t) {
    *out = *it;
    return true;
  }
  if (it == tr.begin()) return false;
  const Truth& b = *it;
  const Truth& a = *(it - 1);
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  out->t = t;
  out->pos = {a.pos.lat_rad + f * (b.pos.lat_rad - a.pos.lat_rad),
              a.pos.lon_rad + f * (b.pos.lon_rad - a.pos.lon_rad),
              a.pos.h_m + f * (b.pos.h_m - a.pos.h_m)};
  out->v = a.v + f * (b.v - a.v);
  out->q = a.q.slerp(f, b.q);
  return true;
}

}  // namespace fusion::app
