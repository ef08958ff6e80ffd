#include "fusion/sim/sensor_sim.hpp"

#include <cmath>

#include "fusion/estimation/status.hpp"

namespace fusion::sim {

namespace {
// Each sensor kind gets its own stream of random numbers from the one scenario seed.
uint64_t streamSeed(uint64_t seed, uint64_t kind) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (kind + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
bool inAny(const std::vector<FaultWindow>& w, double t_s) {
  for (const auto& x : w)
    if (x.contains(t_s)) return true;
  return false;
}
std::string offsetText(const char* key, const Vec3& v) {
  return std::string(key) + "=" + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
         std::to_string(v.z());
}
void addEvents(std::vector<FaultEvent>& out, const std::vector<FaultWindow>& w, const char* sensor,
               const char* kind, const char* offset_key = nullptr) {
  auto ns = [](double s) { return static_cast<int64_t>(std::llround(s * 1e9)); };
  for (const auto& x : w)
    out.push_back({ns(x.start_s), ns(x.start_s + x.duration_s), sensor, kind,
                   offset_key ? offsetText(offset_key, x.offset) : ""});
}
}  // namespace

int64_t periodNs(double rate_hz, const std::string& what) {
  if (!(rate_hz > 0) || rate_hz > 1e6)
    throw estimation::ConfigError(what + ".rate_hz", "must be in (0, 1e6] Hz",
                                  std::to_string(rate_hz));
  return std::llround(1e9 / rate_hz);
}

SampleTimes::SampleTimes(int64_t period_ns, const SampleClock& c, uint64_t seed,
                         const std::string& what)
    : period_ns_(period_ns),
      offset_ns_(std::llround(c.offset_s * 1e9)),
      jitter_ns_(c.jitter_s * 1e9),
      rng_(seed) {
  if (!std::isfinite(c.offset_s) || std::abs(static_cast<double>(offset_ns_)) >= period_ns)
    throw estimation::ConfigError(what + ".clock_offset_s", "must be finite and under one period",
                                  std::to_string(c.offset_s));
  if (!(c.jitter_s >= 0) || !(2 * jitter_ns_ < static_cast<double>(period_ns)))
    throw estimation::ConfigError(what + ".clock_jitter_s",
                                  "must be >= 0 and under half a period (samples stay in order)",
                                  std::to_string(c.jitter_s));
}

int64_t SampleTimes::next() {
  int64_t t = k_++ * period_ns_ + offset_ns_;
  if (jitter_ns_ > 0)
    t += std::llround(std::uniform_real_distribution<double>(-1.0, 1.0)(rng_) * jitter_ns_);
  return t;
}

TriadSimulator::TriadSimulator(const TriadModel& m) : m_(m), cal_(m.errors) {
  for (auto& n : noise_)
    n.configure(m.noise);
}

Vec3 TriadSimulator::apply(const Vec3& truth, double temperature_c, double dt_s,
                           std::mt19937_64& rng, bool* saturated) {
  Vec3 disturbed = truth;
  for (int i = 0; i < 3; ++i)
    disturbed[i] += m_.temperature_coefficient[i] * (temperature_c - m_.reference_temperature_c) +
                    noise_[i].sample(dt_s, rng);
  Vec3 raw = cal_.corrupt(disturbed);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(raw[i]) > m_.range) {
      raw[i] = std::copysign(m_.range, raw[i]);
      if (saturated) *saturated = true;
    }
    if (m_.resolution > 0) raw[i] = std::round(raw[i] / m_.resolution) * m_.resolution;
  }
  return raw;
}

Vec3 TriadSimulator::bias() const {
  return m_.errors.bias + Vec3(noise_[0].bias(), noise_[1].bias(), noise_[2].bias());
}

Vec3 TriadSimulator::bias(double temperature_c) const {
  return bias() + m_.temperature_coefficient * (temperature_c - m_.reference_temperature_c);
}

ImuSim::ImuSim(const TrajectoryConfig& trajectory, const ImuSimConfig& config)
    : traj_(trajectory),
      c_(config),
      times_(sim::periodNs(config.rate_hz, "imu"), config.clock, streamSeed(config.seed, 11),
             "imu"),
      R_sb_(nav::dcmFromEuler(config.mounting).transpose()),
      rng_(streamSeed(config.seed, 1)),
      gyro_(config.gyro),
      accel_(config.accel) {}

bool ImuSim::next(ImuSample& out, TruthState* truth) {
  for (;;) {
    const int64_t t = times_.next();
    if (t > traj_.durationNs()) return false;
    if (t < 0) continue;  // a clock behind the scenario's start: its first sample is before it
    const TruthState s = traj_.at(t);
    const double dt = static_cast<double>(times_.periodNs()) * 1e-9;
    out.t_ns = t;
    out.temperature_c = c_.temperature_c + c_.temperature_rate_cps * static_cast<double>(t) * 1e-9;
    out.saturated = false;
    out.gyro_radps = gyro_.apply(R_sb_ * s.w_ib_b, out.temperature_c, dt, rng_, &out.saturated);
    out.accel_mps2 = accel_.apply(R_sb_ * s.f_b, out.temperature_c, dt, rng_, &out.saturated);
    gyro_bias_ = gyro_.bias(out.temperature_c);
    accel_bias_ = accel_.bias(out.temperature_c);
    if (truth) *truth = s;
    // An outage drops samples after their noise was drawn: nothing else changes.
    if (!inAny(c_.outages, static_cast<double>(t) * 1e-9)) return true;
  }
}

std::vector<FaultEvent> ImuSim::faults() const {
  std::vector<FaultEvent> out;
  addEvents(out, c_.outages, "imu", "outage");
  return out;
}

Vec3 magneticFieldNed(double intensity, double inclination_rad, double declination_rad) {
  return intensity * Vec3(std::cos(inclination_rad) * std::cos(declination_rad),
                          std::cos(inclination_rad) * std::sin(declination_rad),
                          std::sin(inclination_rad));
}

MagSim::MagSim(const TrajectoryConfig& trajectory, const MagSimConfig& config)
    : traj_(trajectory),
      c_(config),
      times_(sim::periodNs(config.rate_hz, "mag"), config.clock, streamSeed(config.seed, 12),
             "mag"),
      R_sb_(nav::dcmFromEuler(config.mounting).transpose()),
      field_n_(
          magneticFieldNed(config.intensity_uT, config.inclination_rad, config.declination_rad)),
      rng_(streamSeed(config.seed, 2)),
      triad_(config.triad) {}

bool MagSim::next(MagSample& out, TruthState* truth) {
  for (;;) {
    const int64_t t = times_.next();
    if (t > traj_.durationNs()) return false;
    if (t < 0) continue;
    const TruthState s = traj_.at(t);
    const Vec3 m_b = s.q_nb.toRotationMatrix().transpose() * field_n_;
    out.t_ns = t;
    out.field_uT = triad_.apply(R_sb_ * m_b, c_.triad.reference_temperature_c,
                                static_cast<double>(times_.periodNs()) * 1e-9, rng_, nullptr);
    const double ts = static_cast<double>(t) * 1e-9;
    for (const auto& st : c_.steps)
      if (st.contains(ts)) out.field_uT += st.offset;
    if (truth) *truth = s;
    if (!inAny(c_.outages, ts)) return true;
  }
}

std::vector<FaultEvent> MagSim::faults() const {
  std::vector<FaultEvent> out;
  addEvents(out, c_.outages, "mag", "outage");
  addEvents(out, c_.steps, "mag", "step", "offset_uT");
  return out;
}

GnssSim::GnssSim(const TrajectoryConfig& trajectory, const GnssSimConfig& config)
    : traj_(trajectory),
      c_(config),
      times_(sim::periodNs(config.rate_hz, "gnss"), config.clock, streamSeed(config.seed, 13),
             "gnss"),
      rng_(streamSeed(config.seed, 3)) {
  if (!(c_.latency_s >= 0))
    throw estimation::ConfigError("gnss.latency_s", "must be >= 0", std::to_string(c_.latency_s));
  for (int i = 0; i < 3; ++i)
    if (!(c_.pos_std_m[i] > 0) || !(c_.vel_std_mps[i] > 0))
      throw estimation::ConfigError("gnss.pos_std_m / vel_std_mps", "must be > 0", "a value <= 0");
}

bool GnssSim::next(GnssSample& out, TruthState* truth) {
  for (;;) {
    const int64_t t = times_.next();
    if (t > traj_.durationNs()) return false;
    if (t < 0) continue;
    const double ts = static_cast<double>(t) * 1e-9;
    const TruthState s = traj_.at(t);
    // The noise is drawn for every epoch, outage or not, so an outage changes nothing else.
    Vec3 dp, dv;
    for (int i = 0; i < 3; ++i)
      dp[i] = c_.pos_std_m[i] * normal_(rng_);
    for (int i = 0; i < 3; ++i)
      dv[i] = c_.vel_std_mps[i] * normal_(rng_);
    if (inAny(c_.outages, ts)) continue;
    const nav::Mat3 R_nb = s.q_nb.toRotationMatrix();
    Vec3 offset = R_nb * c_.lever_arm_b_m + dp;
    std::string fault;
    for (const auto& j : c_.jumps)
      if (j.contains(ts)) {
        offset += j.offset;
        fault = "jump";
      }
    if (inAny(c_.freezes, ts) && have_last_) {
      out = last_;
      out.fault = "frozen";
    } else {
      out.pos = nav::wgs84::nedToGeodetic(offset, s.pos);
      out.v_n = s.v_n + R_nb * s.w_nb_b.cross(c_.lever_arm_b_m) + dv;
      out.pos_std_m = c_.pos_std_m;
      out.vel_std_mps = c_.vel_std_mps;
      out.fault = fault;
      last_ = out;
      have_last_ = true;
    }
    out.t_ns = t;
    out.available_ns = t + std::llround(c_.latency_s * 1e9);
    if (truth) *truth = s;
    return true;
  }
}

std::vector<FaultEvent> GnssSim::faults() const {
  std::vector<FaultEvent> out;
  addEvents(out, c_.outages, "gnss", "outage");
  addEvents(out, c_.jumps, "gnss", "jump", "offset_ned_m");
  addEvents(out, c_.freezes, "gnss", "frozen");
  return out;
}

}  // namespace fusion::sim
