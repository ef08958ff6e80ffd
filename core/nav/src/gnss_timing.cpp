#include "fusion/nav/gnss_timing.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace fusion::nav {

namespace {

double seconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

double wrapPi(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

// One position difference: a velocity (horizontal) at the midpoint of two fixes around fix k.
struct Difference {
  double t_s;     // midpoint
  double vn, ve;  // from positions
};

// The fixes' differences k-1 .. k+1 with both gaps within max_gap_s.
std::vector<Difference> positionDifferences(const std::vector<TimingFix>& fx, double t0,
                                            double max_gap_s) {
  std::vector<Difference> d;
  for (std::size_t k = 1; k + 1 < fx.size(); ++k) {
    const double ta = seconds(fx[k - 1].t_ns) - t0, tk = seconds(fx[k].t_ns) - t0,
                 tb = seconds(fx[k + 1].t_ns) - t0;
    if (tk - ta > max_gap_s || tb - tk > max_gap_s || !(tb > ta)) continue;
    const Vec3 dp = fx[k + 1].p_ned_m - fx[k - 1].p_ned_m;
    if (!dp.allFinite()) continue;
    d.push_back({0.5 * (ta + tb), dp.x() / (tb - ta), dp.y() / (tb - ta)});
  }
  return d;
}

// The grid search and its parabola: ms(shift) for shifts -S..S; the best, refined.
struct Search {
  double best = 0, ms_zero = 0, ms_best = 0, curvature = 0;
  bool at_edge = false;
};
Search search(const GnssTimingConfig& c, const std::function<double(double)>& ms) {
  const int n = static_cast<int>(std::floor(c.search_s / c.step_s + 1e-9));
  std::vector<double> v(static_cast<std::size_t>(2 * n + 1));
  int ib = 0;
  for (int i = -n; i <= n; ++i) {
    v[static_cast<std::size_t>(i + n)] = ms(i * c.step_s);
    if (v[static_cast<std::size_t>(i + n)] < v[static_cast<std::size_t>(ib + n)]) ib = i;
  }
  Search s;
  s.ms_zero = v[static_cast<std::size_t>(n)];
  s.best = ib * c.step_s;
  s.ms_best = v[static_cast<std::size_t>(ib + n)];
  if (ib == -n || ib == n) {
    s.at_edge = true;
    return s;
  }
  const double a = v[static_cast<std::size_t>(ib - 1 + n)], b = s.ms_best,
               e = v[static_cast<std::size_t>(ib + 1 + n)];
  const double den = a - 2 * b + e;
  s.curvature = den / (c.step_s * c.step_s);
  if (den > 0) {
    const double x = 0.5 * (a - e) / den;  // in steps, within (-0.5, 0.5) for a true minimum
    s.best += x * c.step_s;
    s.ms_best = ms(s.best);
  }
  return s;
}

TimingFit fitFrom(const Search& s, int samples, double scale_rms) {
  TimingFit f;
  f.samples = samples;
  f.lag_s = s.best;
  f.rms_at_zero = std::sqrt(s.ms_zero) * scale_rms;
  f.rms_at_lag = std::sqrt(s.ms_best) * scale_rms;
  f.curvature = s.curvature;
  f.valid = !s.at_edge;  // the caller says why not
  return f;
}

// Velocity of the receiver at time t (s since t0) by linear interpolation between the two fixes
// around it, both with a velocity, at most max_gap_s apart.
bool velocityAt(const std::vector<TimingFix>& fx, const std::vector<double>& ft, double t,
                double max_gap_s, double* vn, double* ve) {
  const auto it = std::upper_bound(ft.begin(), ft.end(), t);
  if (it == ft.begin() || it == ft.end()) return false;
  const std::size_t b = static_cast<std::size_t>(it - ft.begin()), a = b - 1;
  if (ft[b] - ft[a] > max_gap_s) return false;
  const Vec3 &va = fx[a].v_ned_mps, &vb = fx[b].v_ned_mps;
  if (!va.allFinite() || !vb.allFinite()) return false;
  const double w = (t - ft[a]) / (ft[b] - ft[a]);
  *vn = va.x() + w * (vb.x() - va.x());
  *ve = va.y() + w * (vb.y() - va.y());
  return true;
}

}  // namespace

GnssTimingResult estimateGnssTiming(const std::vector<TimingImuSample>& imu,
                                    const std::vector<TimingFix>& fixes,
                                    const GnssTimingConfig& c) {
  GnssTimingResult r;
  const std::string span = std::to_string(c.search_s);
  if (fixes.size() < 3) {
    r.velocity_lag.why = r.imu_offset.why = "fewer than 3 fixes";
    return r;
  }
  const double t0 = seconds(fixes.front().t_ns);
  std::vector<double> ft(fixes.size());
  for (std::size_t k = 0; k < fixes.size(); ++k)
    ft[k] = seconds(fixes[k].t_ns) - t0;
  const std::vector<Difference> diffs = positionDifferences(fixes, t0, c.max_fix_gap_s);

  // --- The receiver's velocity against its own positions.
  {
    std::vector<const Difference*> use;
    for (const Difference& d : diffs) {
      if (std::hypot(d.vn, d.ve) < c.min_speed_mps) continue;
      double vn, ve;
      if (velocityAt(fixes, ft, d.t_s - c.search_s, c.max_fix_gap_s, &vn, &ve) &&
          velocityAt(fixes, ft, d.t_s + c.search_s, c.max_fix_gap_s, &vn, &ve)) {
        // every shift in between must interpolate too (no gap, no fix without velocity)
        bool all = true;
        for (double s = -c.search_s; s <= c.search_s && all; s += c.step_s)
          all = velocityAt(fixes, ft, d.t_s + s, c.max_fix_gap_s, &vn, &ve);
        if (all) use.push_back(&d);
      }
    }
    if (static_cast<int>(use.size()) < c.min_samples) {
      r.velocity_lag.why = "only " + std::to_string(use.size()) +
                           " position differences faster than the speed bound with a velocity "
                           "around them (at least " +
                           std::to_string(c.min_samples) + " needed)";
      r.velocity_lag.samples = static_cast<int>(use.size());
    } else {
      const auto ms = [&](double s) {
        double sum = 0;
        for (const Difference* d : use) {
          double vn = 0, ve = 0;
          velocityAt(fixes, ft, d->t_s + s, c.max_fix_gap_s, &vn, &ve);
          sum += (d->vn - vn) * (d->vn - vn) + (d->ve - ve) * (d->ve - ve);
        }
        return sum / static_cast<double>(use.size());
      };
      r.velocity_lag = fitFrom(search(c, ms), static_cast<int>(use.size()), 1.0);
      if (!r.velocity_lag.valid)
        r.velocity_lag.why = "the best shift is at the edge of +-" + span + " s";
    }
  }

  // --- The IMU against the positions: turn rate about the vertical.
  if (imu.size() < 2) {
    r.imu_offset.why = "fewer than 2 IMU samples";
    return r;
  }
  Vec3 mean_f = Vec3::Zero();
  for (const TimingImuSample& s : imu)
    mean_f += s.f_b;
  if (!(mean_f.norm() > 0) || !mean_f.allFinite()) {
    r.imu_offset.why = "no mean specific force: the vertical is unknown";
    return r;
  }
  const Vec3 up = mean_f.normalized();
  // Cumulative integral of the rate about down (course rate) at the IMU stamps; a gap of more
  // than 0.1 s breaks it (counted, so that no difference spans one).
  std::vector<double> it(imu.size()), cum(imu.size(), 0.0);
  std::vector<int> gaps(imu.size(), 0);
  for (std::size_t i = 0; i < imu.size(); ++i) {
    it[i] = seconds(imu[i].t_ns) - t0;
    if (i == 0) continue;
    const double dt = it[i] - it[i - 1];
    const double ra = -imu[i - 1].w_ib_b.dot(up), rb = -imu[i].w_ib_b.dot(up);
    cum[i] = cum[i - 1] + 0.5 * (ra + rb) * dt;
    gaps[i] = gaps[i - 1] + (dt > 0.1 ? 1 : 0);
  }
  const auto integralAt = [&](double t, double* v, int* g) {
    const auto p = std::upper_bound(it.begin(), it.end(), t);
    if (p == it.begin() || p == it.end()) return false;
    const std::size_t b = static_cast<std::size_t>(p - it.begin()), a = b - 1;
    const double w = (t - it[a]) / (it[b] - it[a]);
    *v = cum[a] + w * (cum[b] - cum[a]);
    *g = gaps[b];
    return true;
  };
  struct Course {
    double t_s, course;
  };
  std::vector<Course> courses;
  for (const Difference& d : diffs)
    if (std::hypot(d.vn, d.ve) >= c.min_speed_mps)
      courses.push_back({d.t_s, std::atan2(d.ve, d.vn)});
  struct Pair {
    double ta, tb, dc;
  };
  std::vector<Pair> pairs;
  for (std::size_t j = 0, l = 0; j < courses.size(); ++j) {
    l = std::max(l, j + 1);
    while (l < courses.size() && courses[l].t_s - courses[j].t_s < c.course_span_s)
      ++l;
    if (l >= courses.size()) break;
    const double span_s = courses[l].t_s - courses[j].t_s;
    if (span_s > 1.5 * c.course_span_s) continue;
    double va, vb;
    int ga, gb;
    if (!integralAt(courses[j].t_s - c.search_s, &va, &ga) ||
        !integralAt(courses[l].t_s + c.search_s, &vb, &gb) || ga != gb)
      continue;
    pairs.push_back(
        {courses[j].t_s, courses[l].t_s, wrapPi(courses[l].course - courses[j].course)});
  }
  for (const Pair& p : pairs)
    r.turn_used_rad += std::abs(p.dc);
  r.imu_offset.samples = static_cast<int>(pairs.size());
  if (static_cast<int>(pairs.size()) < c.min_samples) {
    r.imu_offset.why = "only " + std::to_string(pairs.size()) +
                       " course changes of a moving vehicle with IMU data around them (at least " +
                       std::to_string(c.min_samples) + " needed)";
    return r;
  }
  if (r.turn_used_rad < c.min_turn_rad) {
    r.imu_offset.why = "the vehicle hardly turns (" + std::to_string(r.turn_used_rad * 180 / kPi) +
                       " deg of course change in all, at least " +
                       std::to_string(c.min_turn_rad * 180 / kPi) + " needed)";
    return r;
  }
  // Least squares dc = a g + b dt for one shift: a the scale, b the course rate the gyro misses.
  const auto fit = [&](double s, double* a, double* b) {
    double sgg = 0, sgd = 0, sdd = 0, sgc = 0, sdc = 0;
    std::vector<double> g(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      double va, vb;
      int ga, gb;
      integralAt(pairs[k].ta + s, &va, &ga);
      integralAt(pairs[k].tb + s, &vb, &gb);
      g[k] = vb - va;
      const double dt = pairs[k].tb - pairs[k].ta;
      sgg += g[k] * g[k];
      sgd += g[k] * dt;
      sdd += dt * dt;
      sgc += g[k] * pairs[k].dc;
      sdc += dt * pairs[k].dc;
    }
    const double det = sgg * sdd - sgd * sgd;
    *a = det != 0 ? (sgc * sdd - sgd * sdc) / det : 0;
    *b = det != 0 ? (sgg * sdc - sgd * sgc) / det : 0;
    double sum = 0;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const double e = pairs[k].dc - *a * g[k] - *b * (pairs[k].tb - pairs[k].ta);
      sum += e * e;
    }
    return sum / static_cast<double>(pairs.size());
  };
  const Search s = search(c, [&](double sh) {
    double a, b;
    return fit(sh, &a, &b);
  });
  r.imu_offset = fitFrom(s, static_cast<int>(pairs.size()), 1.0);
  if (!r.imu_offset.valid) r.imu_offset.why = "the best shift is at the edge of +-" + span + " s";
  double a = 1, b = 0;
  fit(s.best, &a, &b);
  if (!(a > 0)) {
    r.imu_offset.valid = false;
    r.imu_offset.why = "the gyro's turn rate does not follow the course (scale " +
                       std::to_string(a) + "): is this IMU on the vehicle of these fixes?";
    return r;
  }
  r.gyro_vertical_scale = a;
  r.gyro_vertical_bias_radps = -b / a;
  return r;
}

}  // namespace fusion::nav
