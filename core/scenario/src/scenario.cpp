#include "fusion/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "fusion/estimation/status.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::scenario {

using runtime::ConfigIssue;
using runtime::LaunchError;

namespace {

using nav::kDegToRad;
using sim::Vec3;

struct Check {
  std::string file;
  std::vector<ConfigIssue> issues;

  void add(const YAML::Node& n, const std::string& path, const std::string& rule,
           const std::string& value) {
    ConfigIssue i{file, 0, 0, path, rule, value};
    if (n.IsDefined() && n.Mark().line >= 0) {
      i.line = n.Mark().line + 1;
      i.column = n.Mark().column + 1;
    }
    issues.push_back(i);
  }
  static std::string show(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }
  // Every key of n must be in `known`.
  bool keys(const YAML::Node& n, const std::string& path, const std::set<std::string>& known) {
    if (!n.IsMap()) {
      add(n, path, "must be a mapping", show(n));
      return false;
    }
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (!known.count(k)) {
        std::string list;
        for (const auto& s : known)
          list += (list.empty() ? "" : ", ") + s;
        add(kv.first, path.empty() ? k : path + "." + k, "unknown key (known: " + list + ")", k);
      }
    }
    return true;
  }
  double num(const YAML::Node& parent, const std::string& path, const char* key, double def,
             double lo = -INFINITY, double hi = INFINITY) {
    const YAML::Node n = parent[key];
    if (!n) return def;
    const std::string p = path + "." + key;
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      add(n, p, "must be a number", show(n));
      return def;
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      add(n, p, "must be finite and in [" + fmt(lo) + ", " + fmt(hi) + "]", show(n));
      return def;
    }
    return v;
  }
  std::vector<double> list(const YAML::Node& parent, const std::string& path, const char* key,
                           std::size_t size) {
    const YAML::Node n = parent[key];
    std::vector<double> out(size, 0.0);
    if (!n) return out;
    const std::string p = path + "." + key;
    if (!n.IsSequence() || n.size() != size) {
      add(n, p, "must be a list of " + std::to_string(size) + " numbers", show(n));
      return out;
    }
    for (std::size_t i = 0; i < size; ++i) {
      try {
        out[i] = n[i].as<double>();
        if (!std::isfinite(out[i])) throw YAML::Exception(YAML::Mark(), "");
      } catch (const YAML::Exception&) {
        add(n[i], p + "[" + std::to_string(i) + "]", "must be a finite number", show(n[i]));
      }
    }
    return out;
  }
  Vec3 vec(const YAML::Node& parent, const std::string& path, const char* key, double scale = 1) {
    const auto l = list(parent, path, key, 3);
    return Vec3(l[0], l[1], l[2]) * scale;
  }
  static std::string fmt(double v) {
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    std::ostringstream os;
    os << v;
    return os.str();
  }
};

nav::EulerZYX mounting(Check& c, const YAML::Node& n, const std::string& path) {
  const Vec3 rpy = c.vec(n, path, "mounting_rpy_deg", kDegToRad);
  return nav::EulerZYX{rpy.z(), rpy.y(), rpy.x()};
}

// A triad block; `u` is the unit suffix (dps, mps2, uT) and `to_si` its factor to SI.
sim::TriadModel triad(Check& c, const YAML::Node& n, const std::string& path, const std::string& u,
                      double to_si) {
  sim::TriadModel m;
  if (!n) return m;
  const std::string bias = u == "uT" ? "hard_iron_uT" : "bias_" + u;
  c.keys(n, path,
         {"noise_density_" + u + "_rthz", bias, "random_walk_" + u + "_per_s_rthz",
          "instability_" + u, "instability_tau_s", "scale_factor_error_ppm", "misalignment_mrad",
          "temperature_coefficient_" + u + "_per_c", "range_" + u, "resolution_" + u,
          "reference_temperature_c"});
  m.noise.white_density = c.num(n, path, ("noise_density_" + u + "_rthz").c_str(), 0, 0) * to_si;
  m.noise.random_walk_density =
      c.num(n, path, ("random_walk_" + u + "_per_s_rthz").c_str(), 0, 0) * to_si;
  m.noise.instability_sigma = c.num(n, path, ("instability_" + u).c_str(), 0, 0) * to_si;
  m.noise.instability_tau_s = c.num(n, path, "instability_tau_s", 100, 1e-3);
  m.errors.bias = c.vec(n, path, bias.c_str(), to_si);
  m.errors.scale_factor_error = c.vec(n, path, "scale_factor_error_ppm", 1e-6);
  const auto mis = c.list(n, path, "misalignment_mrad", 6);
  m.errors.d_xy = mis[0] * 1e-3;
  m.errors.d_xz = mis[1] * 1e-3;
  m.errors.d_yx = mis[2] * 1e-3;
  m.errors.d_yz = mis[3] * 1e-3;
  m.errors.d_zx = mis[4] * 1e-3;
  m.errors.d_zy = mis[5] * 1e-3;
  m.temperature_coefficient =
      c.vec(n, path, ("temperature_coefficient_" + u + "_per_c").c_str(), to_si);
  m.reference_temperature_c = c.num(n, path, "reference_temperature_c", 25.0, -100, 200);
  m.range = c.num(n, path, ("range_" + u).c_str(), INFINITY, 0) * to_si;
  m.resolution = c.num(n, path, ("resolution_" + u).c_str(), 0, 0) * to_si;
  return m;
}

// A list of fault windows, `{start_s, duration_s}` each, plus `offset_key` (a 3-vector) when the
// fault has an offset.
// A stream's own sample clock (sim::SampleClock): a constant offset under one period and a jitter
// under half of one, so the samples stay in order.
sim::SampleClock sampleClock(Check& c, const YAML::Node& n, const std::string& sensor,
                             double rate_hz) {
  const double T = 1.0 / rate_hz;
  sim::SampleClock k;
  k.offset_s = c.num(n, sensor, "clock_offset_s", 0, -0.999 * T, 0.999 * T);
  k.jitter_s = c.num(n, sensor, "clock_jitter_s", 0, 0, 0.499 * T);
  return k;
}

std::vector<sim::FaultWindow> windows(Check& c, const YAML::Node& n, const std::string& sensor,
                                      const char* key, const char* offset_key) {
  std::vector<sim::FaultWindow> out;
  const YAML::Node l = n[key];
  if (!l) return out;
  const std::string p = sensor + "." + key;
  if (!l.IsSequence()) {
    c.add(l, p, "must be a list of {start_s, duration_s}", Check::show(l));
    return out;
  }
  for (std::size_t i = 0; i < l.size(); ++i) {
    const std::string q = p + "[" + std::to_string(i) + "]";
    std::set<std::string> known = {"start_s", "duration_s"};
    if (offset_key) known.insert(offset_key);
    if (!c.keys(l[i], q, known)) continue;
    if (!l[i]["start_s"] || !l[i]["duration_s"])
      c.add(l[i], q, "needs start_s and duration_s", Check::show(l[i]));
    if (offset_key && !l[i][offset_key])
      c.add(l[i], q, std::string("needs ") + offset_key, Check::show(l[i]));
    out.push_back({c.num(l[i], q, "start_s", 0, 0), c.num(l[i], q, "duration_s", 0, 0),
                   offset_key ? c.vec(l[i], q, offset_key) : Vec3::Zero()});
  }
  return out;
}

// gnss.constellation: a simulated GPS constellation (sim::ConstellationScenario).
void constellation(Check& c, const YAML::Node& n, sim::ConstellationScenario& k) {
  const std::string p = "gnss.constellation";
  if (!c.keys(n, p,
              {"gps_week", "gps_tow_s", "phase_deg", "elevation_mask_deg", "code_sigma_m",
               "range_rate_sigma_mps", "clock_bias_m", "clock_drift_mps", "clock_phase_psd_m2ps",
               "clock_frequency_psd_m2ps3", "few_satellites"}))
    return;
  k.enabled = true;
  k.gps_week = static_cast<int>(c.num(n, p, "gps_week", 2300, 0, 10000));
  k.gps_tow_s = c.num(n, p, "gps_tow_s", 0, 0, 604799);
  k.phase_rad = c.num(n, p, "phase_deg", 0, -360, 360) * kDegToRad;
  k.elevation_mask_rad = c.num(n, p, "elevation_mask_deg", 10, 0, 90) * kDegToRad;
  k.code_sigma_m = c.num(n, p, "code_sigma_m", 1.0, 1e-3, 1e3);
  k.range_rate_sigma_mps = c.num(n, p, "range_rate_sigma_mps", 0.05, 1e-4, 100);
  k.clock_bias_m = c.num(n, p, "clock_bias_m", 3e4, -3e5, 3e5);
  k.clock_drift_mps = c.num(n, p, "clock_drift_mps", 1.5, -1e3, 1e3);
  k.clock_phase_psd_m2ps = c.num(n, p, "clock_phase_psd_m2ps", 0.01, 0, 1e6);
  k.clock_frequency_psd_m2ps3 = c.num(n, p, "clock_frequency_psd_m2ps3", 0.04, 0, 1e6);
  if (const YAML::Node l = n["few_satellites"]) {
    const std::string q = p + ".few_satellites";
    if (!l.IsSequence()) {
      c.add(l, q, "must be a list of {start_s, duration_s, count}", Check::show(l));
      return;
    }
    for (std::size_t i = 0; i < l.size(); ++i) {
      const std::string e = q + "[" + std::to_string(i) + "]";
      if (!c.keys(l[i], e, {"start_s", "duration_s", "count"})) continue;
      if (!l[i]["start_s"] || !l[i]["duration_s"] || !l[i]["count"])
        c.add(l[i], e, "needs start_s, duration_s and count", Check::show(l[i]));
      k.few_satellites.push_back({c.num(l[i], e, "start_s", 0, 0),
                                  c.num(l[i], e, "duration_s", 0, 0),
                                  static_cast<int>(c.num(l[i], e, "count", 0, 0, 64))});
    }
  }
}

Scenario parse(const YAML::Node& root, Check& c) {
  Scenario s;
  if (!c.keys(root, "", {"name", "vehicle", "seed", "start", "segments", "imu", "mag", "gnss"}))
    throw LaunchError(c.issues);
  s.name = root["name"] ? root["name"].as<std::string>() : "scenario";
  uint64_t seed = 1;
  if (root["seed"]) {
    try {
      seed = root["seed"].as<uint64_t>();
    } catch (const YAML::Exception&) {
      c.add(root["seed"], "seed", "must be a non-negative integer", Check::show(root["seed"]));
    }
  }
  sim::TrajectoryConfig& t = s.trajectory;
  if (root["vehicle"]) {
    const std::string v = root["vehicle"].as<std::string>();
    if (v == "ground")
      t.vehicle = sim::VehicleKind::kGround;
    else if (v == "multicopter")
      t.vehicle = sim::VehicleKind::kMulticopter;
    else
      c.add(root["vehicle"], "vehicle", "must be one of: ground, multicopter", v);
  }
  const YAML::Node st = root["start"];
  if (!st) {
    c.add(root, "start", "required key missing (lat_deg, lon_deg, alt_m, heading_deg)", "");
  } else if (c.keys(
                 st, "start",
                 {"lat_deg", "lon_deg", "alt_m", "heading_deg", "speed_mps", "flight_path_deg"})) {
    t.start = nav::wgs84::fromDegrees(c.num(st, "start", "lat_deg", 0, -89.9, 89.9),
                                      c.num(st, "start", "lon_deg", 0, -180, 180),
                                      c.num(st, "start", "alt_m", 0, -1000, 20000));
    t.heading_rad = c.num(st, "start", "heading_deg", 0, -360, 360) * kDegToRad;
    t.speed_mps = c.num(st, "start", "speed_mps", 0, 0, 1000);
    t.flight_path_rad = c.num(st, "start", "flight_path_deg", 0, -80, 80) * kDegToRad;
  }
  const YAML::Node segs = root["segments"];
  if (!segs || !segs.IsSequence() || segs.size() == 0) {
    c.add(segs ? segs : root, "segments", "must be a non-empty list of segments", "");
  } else {
    const std::set<std::string> types = {"stationary", "accelerate", "cruise",
                                         "turn",       "climb",      "manoeuvre"};
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const YAML::Node n = segs[i];
      const std::string p = "segments[" + std::to_string(i) + "]";
      if (!c.keys(n, p,
                  {"type", "duration_s", "accel_mps2", "turn_rate_dps", "pitch_rate_dps",
                   "transition_s"}))
        continue;
      sim::Segment seg;
      seg.type = n["type"] ? n["type"].as<std::string>() : "";
      if (!types.count(seg.type))
        c.add(n["type"] ? n["type"] : n, p + ".type",
              "must be one of: accelerate, climb, cruise, manoeuvre, stationary, turn", seg.type);
      if (!n["duration_s"]) c.add(n, p + ".duration_s", "required key missing", "");
      seg.duration_s = c.num(n, p, "duration_s", 1, 1e-3, 1e6);
      seg.accel_mps2 = c.num(n, p, "accel_mps2", 0, -50, 50);
      seg.turn_rate_radps = c.num(n, p, "turn_rate_dps", 0, -360, 360) * kDegToRad;
      seg.pitch_rate_radps = c.num(n, p, "pitch_rate_dps", 0, -90, 90) * kDegToRad;
      seg.transition_s = c.num(n, p, "transition_s", -1, 0);
      t.segments.push_back(seg);
    }
  }
  if (const YAML::Node n = root["imu"]) {
    if (c.keys(n, "imu",
               {"rate_hz", "mounting_rpy_deg", "temperature_c", "temperature_rate_cps", "gyro",
                "accel", "outages", "clock_offset_s", "clock_jitter_s"})) {
      s.imu.outages = windows(c, n, "imu", "outages", nullptr);
      s.imu.rate_hz = c.num(n, "imu", "rate_hz", 100, 1, 100000);
      s.imu.mounting = mounting(c, n, "imu");
      s.imu.temperature_c = c.num(n, "imu", "temperature_c", 25, -100, 200);
      s.imu.temperature_rate_cps = c.num(n, "imu", "temperature_rate_cps", 0, -10, 10);
      s.imu.clock = sampleClock(c, n, "imu", s.imu.rate_hz);
      s.imu.gyro = triad(c, n["gyro"], "imu.gyro", "dps", kDegToRad);
      s.imu.accel = triad(c, n["accel"], "imu.accel", "mps2", 1.0);
    }
  }
  if (const YAML::Node n = root["mag"]) {
    if (c.keys(n, "mag",
               {"rate_hz", "intensity_uT", "inclination_deg", "declination_deg", "mounting_rpy_deg",
                "hard_iron_uT", "scale_factor_error_ppm", "misalignment_mrad",
                "noise_density_uT_rthz", "outages", "steps", "clock_offset_s", "clock_jitter_s"})) {
      s.mag.outages = windows(c, n, "mag", "outages", nullptr);
      s.mag.steps = windows(c, n, "mag", "steps", "offset_uT");
      s.mag.rate_hz = c.num(n, "mag", "rate_hz", 50, 0.1, 10000);
      s.mag.clock = sampleClock(c, n, "mag", s.mag.rate_hz);
      s.mag.intensity_uT = c.num(n, "mag", "intensity_uT", 50, 1, 1000);
      s.mag.inclination_rad = c.num(n, "mag", "inclination_deg", 60, -90, 90) * kDegToRad;
      s.mag.declination_rad = c.num(n, "mag", "declination_deg", 0, -180, 180) * kDegToRad;
      s.mag.mounting = mounting(c, n, "mag");
      YAML::Node tri;  // the triad keys live in the mag block itself
      for (const char* k :
           {"hard_iron_uT", "scale_factor_error_ppm", "misalignment_mrad", "noise_density_uT_rthz"})
        if (n[k]) tri[k] = n[k];
      s.mag.triad = triad(c, tri, "mag", "uT", 1.0);
    }
  }
  if (const YAML::Node n = root["gnss"]) {
    if (c.keys(n, "gnss",
               {"rate_hz", "latency_s", "pos_std_m", "vel_std_mps", "lever_arm_m", "outages",
                "jumps", "freezes", "clock_offset_s", "clock_jitter_s", "constellation"})) {
      s.gnss.rate_hz = c.num(n, "gnss", "rate_hz", 10, 0.01, 100);
      s.gnss.latency_s = c.num(n, "gnss", "latency_s", 0, 0, 10);
      s.gnss.clock = sampleClock(c, n, "gnss", s.gnss.rate_hz);
      if (n["pos_std_m"]) s.gnss.pos_std_m = c.vec(n, "gnss", "pos_std_m");
      if (n["vel_std_mps"]) s.gnss.vel_std_mps = c.vec(n, "gnss", "vel_std_mps");
      for (int i = 0; i < 3; ++i)
        if (!(s.gnss.pos_std_m[i] > 0) || !(s.gnss.vel_std_mps[i] > 0))
          c.add(n, "gnss.pos_std_m/vel_std_mps", "every standard deviation must be > 0", "");
      s.gnss.lever_arm_b_m = c.vec(n, "gnss", "lever_arm_m");
      s.gnss.outages = windows(c, n, "gnss", "outages", nullptr);
      s.gnss.jumps = windows(c, n, "gnss", "jumps", "offset_ned_m");
      s.gnss.freezes = windows(c, n, "gnss", "freezes", nullptr);
      if (const YAML::Node k = n["constellation"]) constellation(c, k, s.gnss.constellation);
    }
  }
  s.imu.seed = s.mag.seed = s.gnss.seed = seed;
  if (!c.issues.empty()) throw LaunchError(c.issues);
  // Motion rules (negative speed, moving stationary segments, tilt) from the trajectory itself.
  try {
    sim::Trajectory check(t);
    (void)check;
  } catch (const estimation::ConfigError& e) {
    c.add(root["segments"], e.parameter(), e.rule(), e.value());
    throw LaunchError(c.issues);
  }
  return s;
}

Scenario load(const std::string& text, const std::string& name, bool is_file) {
  Check c;
  c.file = name;
  YAML::Node root;
  try {
    if (is_file) {
      // A device or a huge file would be read for ever (`scenario: /dev/zero`).
      std::error_code ec;
      const auto st = std::filesystem::status(text, ec);
      if (ec || !std::filesystem::exists(st))
        throw LaunchError({{name, 0, 0, "", "cannot read the scenario file", ""}});
      if (!std::filesystem::is_regular_file(st))
        throw LaunchError({{name, 0, 0, "", "the scenario is not a regular file", ""}});
      constexpr std::uintmax_t kMaxBytes = 16u << 20;
      if (std::filesystem::file_size(text, ec) > kMaxBytes)
        throw LaunchError({{name, 0, 0, "", "larger than 16 MiB: not a scenario file",
                            std::to_string(std::filesystem::file_size(text, ec)) + " bytes"}});
    }
    std::string content = text;
    if (is_file) {
      std::ifstream in(text, std::ios::binary);
      if (!in) throw LaunchError({{name, 0, 0, "", "cannot read the scenario file", ""}});
      std::ostringstream ss;
      ss << in.rdbuf();
      content = ss.str();
    }
    runtime::checkYamlSize(content, name);
    root = YAML::Load(content);
  } catch (const YAML::BadFile&) {
    throw LaunchError({{name, 0, 0, "", "cannot read the scenario file", ""}});
  } catch (const YAML::ParserException& e) {
    throw LaunchError(
        {{name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg, ""}});
  }
  // Every shape problem is meant to be reported by the checks; one they miss (found by
  // tests/fuzz/fuzz_scenario: a key looked up in a scalar) still ends as a located error.
  try {
    Scenario s = parse(root, c);
    s.file = name;
    return s;
  } catch (const YAML::Exception& e) {
    throw LaunchError({{name, e.mark.line + 1, e.mark.column + 1, "",
                        "not a scenario of this shape: " + e.msg, ""}});
  }
}

}  // namespace

Scenario loadScenarioFile(const std::string& path) {
  return load(path, path, true);
}
Scenario loadScenarioString(const std::string& yaml, const std::string& name) {
  return load(yaml, name, false);
}

}  // namespace fusion::scenario
