// ins_filter: a strapdown INS with an error-state EKF (core/nav/ins_ekf.hpp), aided by the sensors
// named in `aiding`, fed by the synchronizer's ordered stream. As a local filter of the
// federated design it runs with its information share `beta` (noise and initial covariance
// scaled by 1/beta) and accepts fusion resets from the master; with every sensor and beta = 1 it
// is the centralized baseline. Everything is driven by sample time, so a replay at any speed and
// any process layout gives the same estimates.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include "../common/imu_noise.hpp"
#include "../common/nav_state.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/gnss/tight_coupling.hpp"
#include "fusion/nav/aiding_checks.hpp"
#include "fusion/nav/alignment.hpp"
#include "fusion/nav/compass.hpp"
#include "fusion/nav/imu_noise_check.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/ins_smoother.hpp"
#include "fusion/nav/ins_timeline.hpp"
#include "fusion/nav/magnetic_disturbance.hpp"
#include "fusion/nav/motion_history.hpp"
#include "fusion/runlog/smoother.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "ins_filter_spec.hpp"

namespace fusion::components {
namespace {

using nav::Mat3;
using nav::Vec3;
using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;
constexpr double kDeg = nav::kDegToRad;

}  // namespace

namespace {

class InsFilter : public runtime::Component {
 public:
  static ComponentSpec describe() { return ins_filter::describe(); }

  void configure() override {
    const auto& p = params();
    for (const auto& a : runtime::splitList(p.getString("aiding"))) {
      if (a == "gnss")
        use_gnss_ = true;
      else if (a == "gnss_raw")
        use_raw_ = true;
      else if (a == "mag")
        use_mag_ = true;
      else if (a == "nhc")
        use_nhc_ = true;
      else if (!a.empty())
        throw estimation::ConfigError(name() + ".parameters.aiding",
                                      "unknown aiding (known: gnss, gnss_raw, mag, nhc)", a);
    }
    if (use_gnss_ && use_raw_)
      throw estimation::ConfigError(name() + ".parameters.aiding",
                                    "gnss and gnss_raw are the same receiver's information twice "
                                    "(its fixes are made from its raw measurements): choose one",
                                    p.getString("aiding"));
    tc_.elevation_mask_rad = p.getDouble("raw_elevation_mask_deg") * kDeg;
    tc_.use_range_rates = p.getBool("raw_range_rates");
    tc_.clock_noise.phase_psd_m2ps = p.getDouble("clock_phase_psd_m2ps");
    tc_.clock_noise.frequency_psd_m2ps3 = p.getDouble("clock_frequency_psd_m2ps3");
    raw_scale_ = p.getDouble("raw_variance_scale");
    nav::InsEkfConfig c;
    c.beta = p.getDouble("beta");
    c.noise = imuNoise([&](const char* k) { return p.getDouble(k); });
    c.initial = {p.getDouble("initial_position_sigma_m"),
                 p.getDouble("initial_velocity_sigma_mps"),
                 p.getDouble("initial_tilt_sigma_rad"),
                 p.getDouble("initial_heading_sigma_rad"),
                 p.getDouble("initial_gyro_bias_sigma_dps") * kDeg,
                 p.getDouble("initial_accel_bias_sigma_mps2")};
    const auto& l = p.getDoubleList("lever_arm_m");
    c.lever_arm_b = Vec3(l[0], l[1], l[2]);
    c.gate_probability = p.getDouble("gate_probability");
    c.max_consecutive_rejections = static_cast<int>(p.getInt("max_consecutive_rejections"));
    c.heading_rejections_to_reset = static_cast<int>(p.getInt("heading_rejections_to_reset"));
    ekf_.emplace(c);
    noise_check_.emplace(c.noise.gyro_noise_density, c.noise.accel_noise_density);
    alignment_ns_ = std::llround(p.getDouble("alignment_s") * 1e9);
    frozen_ = nav::FrozenFixCheck(p.getDouble("frozen_speed_mps"));
    nhc_sigma_ = p.getDouble("nhc_sigma_mps");
    nhc_vertical_sigma_ = p.getDouble("nhc_vertical_sigma_mps") > 0
                              ? p.getDouble("nhc_vertical_sigma_mps")
                              : nhc_sigma_;
    nhc_ns_ = std::llround(1e9 / p.getDouble("nhc_rate_hz"));
    publish_ns_ = std::llround(1e9 / p.getDouble("publish_rate_hz"));
    heading_from_mag_ = p.getString("heading_source") == "mag";
    pos_floor_ = p.getDouble("gnss_position_std_floor_m");
    vel_floor_ = p.getDouble("gnss_velocity_std_floor_mps");
    vel_delay_ns_ = std::llround(p.getDouble("gnss_velocity_delay_s") * 1e9);
    declination_ = p.getDouble("declination_deg") * kDeg;
    mag_var_ = std::pow(p.getDouble("mag_heading_std_deg") * kDeg, 2);
    const int64_t aiding_timeout_ns = std::llround(p.getDouble("aiding_timeout_s") * 1e9);
    for (auto& a : aiding_)
      a.monitor = nav::AidingMonitor(aiding_timeout_ns);
    max_imu_gap_s_ = p.getDouble("max_imu_gap_s");
    nav::MagneticDisturbanceConfig field;
    field.magnitude_tolerance_fraction =
        p.getDouble("mag_field_magnitude_tolerance_percent") / 100.0;
    field.inclination_tolerance_rad = p.getDouble("mag_inclination_tolerance_deg") * kDeg;
    field.min_field = p.getDoubleList("mag_field_bounds_uT")[0];
    field.max_field = p.getDoubleList("mag_field_bounds_uT")[1];
    field.learn_samples = 50;  // when the alignment gave no reference
    field_test_ = nav::MagneticDisturbance(field);
    nav::AlignmentConfig ac;
    const std::string hs = p.getString("heading_source");
    ac.heading_source = hs == "mag"     ? nav::HeadingSource::kMagnetometer
                        : hs == "param" ? nav::HeadingSource::kGiven
                                        : nav::HeadingSource::kGnssCourse;
    ac.given_heading_rad = p.getDouble("initial_heading_deg") * kDeg;
    ac.declination_rad = declination_;
    ac.still_s = p.getDouble("alignment_s");
    ac.block_s = p.getDouble("still_block_s");
    ac.still_max_mean_rate_radps = p.getDouble("still_max_mean_rate_radps");
    ac.still_max_gravity_offset_mps2 = p.getDouble("still_max_gravity_offset_mps2");
    ac.still_max_accel_spread_mps2 = p.getDouble("still_max_accel_spread_mps2");
    ac.still_max_rate_spread_radps = p.getDouble("still_max_rate_spread_radps");
    ac.moving_speed_mps = p.getDouble("still_max_gnss_speed_mps");
    ac.course_speed_mps = p.getDouble("course_speed_mps");
    ac.tilt_sigma_rad = c.initial.tilt_rad;
    ac.heading_sigma_rad = c.initial.heading_rad;
    ac.lever_arm_b = c.lever_arm_b;
    align_.emplace(ac);
    if (p.getString("position_source") == "param")
      align_->setPosition(nav::wgs84::fromDegrees(p.getDouble("initial_latitude_deg"),
                                                  p.getDouble("initial_longitude_deg"),
                                                  p.getDouble("initial_height_m")));
    if (heading_from_mag_ && !use_mag_)
      log().info("heading_source mag: the magnetometer gives the initial heading only");
    nav_ = advertise<msg::NavState>("nav");
    health_ = advertise<msg::FilterHealth>("health");
    if (const std::string& f = p.getString("smoother_file"); !f.empty()) {
      try {
        rts_ = std::make_unique<runlog::SmootherWriter>(f);
      } catch (const std::exception&) {
        throw estimation::ConfigError(name() + ".parameters.smoother_file", "cannot be written", f);
      }
    }
    subscribe<msg::SyncedSample>("in", [this](const msg::SyncedSample& m) {
      onSample(m);
      noteSettled();
    });
    if (p.getBool("accept_resets")) {
      subscribe<msg::FusionCommand>("reset", [this](const msg::FusionCommand& m) {
        onCommand(m);
        noteSettled();
      });
      master_period_ns_ = fusionResetMasterPeriod();
      reset_timeout_s_ = p.getDouble("master_timeout_s");
      if (master_period_ns_ > 0)
        every(0.1, [this] {
          checkWait();
          noteSettled();
        });
    }
    if (rejoining() && p.getBool("rejoin_from_master")) {
      const auto masters = ins_filter::mastersOf(launchConfig(), name());
      if (masters.empty()) {
        log().info(
            "rejoining the running vehicle, but no integration_filter lists this filter: "
            "it aligns as at a start");
      } else {
        const runtime::TopicBinding* b = launchConfig().components.at(masters[0]).topic("nav");
        rejoin_window_ns_ = std::llround(p.getDouble("rejoin_window_s") * 1e9);
        rejoin_ = true;
        subscribeTopic<msg::NavState>(b->topic, b->qos,
                                      [this](const msg::NavState& m) { onFused(m); });
        log().info("rejoining the running vehicle: starting from ", masters[0],
                   "'s fused state on ", b->topic, " unless aligned first");
      }
    }
  }

 private:
  // Every sample goes through the inbox: processed at once unless the filter waits at a master
  // grid time for the master's command for it (fusion-reset mode), then kept in order until the
  // command (or the wait's wall-clock bound) lets the filter go on.
  struct Pending {  // an aiding sample waiting for the IMU stream to reach its stamp
    int64_t t;
    bool is_mag;
    Vec3 m;
    msg::GnssFix g;
    std::shared_ptr<const msg::GnssRaw> raw = nullptr;  // a raw epoch (then neither of the others)
  };

  // The period of the integration_filter in fusion_reset mode that lists this filter (0: none).
  int64_t fusionResetMasterPeriod() const {
    for (const auto& [inst, cc] : launchConfig().components) {
      if (cc.type != "integration_filter") continue;
      const auto locals = runtime::splitList(cc.params.getString("locals"));
      if (std::find(locals.begin(), locals.end(), name()) == locals.end()) continue;
      if (cc.params.getString("mode") == "fusion_reset")
        return std::llround(1e9 / cc.params.getDouble("rate_hz"));
    }
    return 0;
  }

  // End-of-run verdicts: a filter that never aligned, an aiding sensor never used.
  void start() override { ran_ = true; }
  // Samples held while the filter waits for its master's command at a fusion time: released by
  // the command, or by the wall-clock bound master_timeout_s.
  bool settled() const override { return settled_.load(std::memory_order_relaxed); }
  void noteSettled() {
    settled_.store(awaiting_ == kNone && inbox_.empty(), std::memory_order_relaxed);
  }
  void stop() override {
    // Verdicts only for a run that ran: not when the node's start failed (a configuration error).
    if (!ran_) return;
    if (!ekf_->initialized()) {
      setProblem("not aligned",
                 first_imu_t_ == kNone
                     ? "never aligned: no IMU sample arrived (is the synchronizer's `sync` "
                       "topic published?)"
                     : "never aligned: " + align_->whyNot());
      return;
    }
    auto unused = [&](bool used, const char* what) {
      if (!used || counter(std::string(what) + "_accepted") > 0) return;
      setProblem(std::string(what) + " unused",
                 std::string(what) + " aiding never used: " +
                     std::to_string(counter(std::string(what) + "_rejected")) +
                     " update(s) rejected, none accepted (none arrived, or all failed their "
                     "checks)");
    };
    unused(use_gnss_, "gnss_pos");
    unused(use_raw_, "gnss_raw_pseudorange");
    unused(use_mag_, "mag");
  }

  void onSample(const msg::SyncedSample& m) {
    if (rejoin_ && !ekf_->initialized()) keepForRejoin(m);
    if (awaiting_ == kNone && inbox_.empty()) {
      if (!process(m)) inbox_.push_back(m);
    } else {
      inbox_.push_back(m);
      drain();
    }
    if (rejoin_fused_) tryRejoin();
  }

  // Rejoining a running vehicle (Component::rejoining): until the filter is started, the sensor
  // stream of the last rejoin_window_s is kept; the first fused estimate of the master inside it
  // starts the filter at its instant with the federated start (x_f, P_f / beta), and the kept
  // samples after it are processed again. The grid times before the newest sample already had
  // their "no estimate" markers: the filter publishes from the next one on.
  void keepForRejoin(const msg::SyncedSample& m) {
    rejoin_buf_.push_back(m);
    const int64_t newest = m.header().stamp_ns();
    while (newest - rejoin_buf_.front().header().stamp_ns() > rejoin_window_ns_)
      rejoin_buf_.pop_front();
  }
  void onFused(const msg::NavState& m) {
    if (!rejoin_ || ekf_->initialized()) return;
    NavEstimate e;
    if (!readNavState(m, &e)) return;  // a marker: the master has fused nothing at that time
    rejoin_fused_ = e;
    tryRejoin();
  }
  void tryRejoin() {
    if (ekf_->initialized()) {  // aligned by itself meanwhile
      endRejoin();
      return;
    }
    const NavEstimate& e = *rejoin_fused_;
    // The IMU samples around the fused instant: t_a <= t_f < t_b.
    const msg::SyncedSample *a = nullptr, *b = nullptr;
    for (const auto& m : rejoin_buf_) {
      if (m.imu().empty()) continue;
      if (m.header().stamp_ns() > e.t_ns) {
        b = &m;
        break;
      }
      a = &m;
    }
    if (!b) return;  // the stream has not reached t_f yet: wait for it
    if (!a) {
      // The first ones may be for times before this process's stream began: expected. More
      // than a few: the master lags this filter's stream by more than rejoin_window_s.
      const int64_t n = ++counter("rejoin_fused_too_old");
      const std::string what =
          "rejoining: the master's fused estimate for t = " + std::to_string(e.t_ns * 1e-9) +
          " s is older than the sensor stream kept (from t = " +
          std::to_string(rejoin_buf_.front().header().stamp_ns() * 1e-9) +
          " s); waiting for a newer one";
      if (n == 1) log().info(what);
      if (n == 5) log().warn(what, " (the 5th: raise rejoin_window_s?)");
      rejoin_fused_.reset();
      return;
    }
    const auto imuOf = [](const msg::SyncedSample& m) {
      return nav::InertialSample{vec(m.imu()[0].angular_rate_radps()),
                                 vec(m.imu()[0].specific_force_mps2())};
    };
    const int64_t t_b = b->header().stamp_ns();
    if (ekf_->reset(e.s, e.bg, e.ba, e.P / ekf_->beta()) != estimation::Status::kOk ||
        !tl_.startBetween(a->header().stamp_ns(), imuOf(*a), t_b, imuOf(*b), e.t_ns)) {
      ++counter("rejoin_refused");
      rejoin_fused_.reset();
      return;
    }
    ++counter("rejoined_from_master");
    log().info("started from the master's fused state at t = ", std::to_string(e.t_ns * 1e-9),
               " s (rejoining the running vehicle: x = x_f, P = P_f / beta), catching up to t = ",
               std::to_string(rejoin_buf_.back().header().stamp_ns() * 1e-9), " s");
    clearProblem("not aligned");
    next_nhc_ = nav::gridCeil(e.t_ns + 1, nhc_ns_);
    // Again, in order: the aiding samples from t_f on, the IMU samples from t_b on (the one at t_b
    // first, which takes the state from t_f to it).
    std::deque<msg::SyncedSample> again;
    for (auto& m : rejoin_buf_) {
      const int64_t t = m.header().stamp_ns();
      if (m.imu().empty() ? t >= e.t_ns : t >= t_b) again.push_back(std::move(m));
    }
    endRejoin();
    inbox_.insert(inbox_.begin(), again.begin(), again.end());
    drain();
  }
  void endRejoin() {
    rejoin_ = false;
    rejoin_fused_.reset();
    rejoin_buf_.clear();
    rejoin_buf_.shrink_to_fit();
  }
  void drain() {
    while (awaiting_ == kNone && !inbox_.empty()) {
      if (!process(inbox_.front())) return;
      inbox_.pop_front();
    }
  }
  // False: the filter stopped at a grid time to wait for the master; m must be processed again.
  bool process(const msg::SyncedSample& m) {
    const int64_t t = m.header().stamp_ns();
    if (!m.imu().empty()) return onImu(t, m.imu()[0]);
    if (!m.mag().empty())
      onMeasurement(t, Pending{t, true, vec(m.mag()[0].field_uT()), {}});
    else if (!m.gnss().empty())
      onMeasurement(t, Pending{t, false, Vec3::Zero(), m.gnss()[0]});
    else if (!m.gnss_raw().empty())
      onMeasurement(
          t,
          Pending{
              t, false, Vec3::Zero(), {}, std::make_shared<const msg::GnssRaw>(m.gnss_raw()[0])});
    return true;
  }

  // An aiding sample. Before alignment it serves the alignment at once; after, it is fused at its
  // own stamp: now if the state is at that instant, else when the IMU stream reaches it.
  void onMeasurement(int64_t t, Pending p) {
    // Before alignment, and for a sensor this filter does not fuse (only checked and counted),
    // nothing depends on the state's instant: no interval is split for it.
    if (!ekf_->initialized() || !(p.is_mag ? use_mag_ : p.raw ? use_raw_ : use_gnss_)) {
      apply(p);
      return;
    }
    if (t < tl_.stateTime()) {  // the ordered stream cannot do this; a foreign publisher can
      ++counter("measurement_rejected_late");
      if (++late_logged_ <= 10)
        log().warn(p.is_mag ? "mag" : "gnss", " sample at t = ", std::to_string(t * 1e-9),
                   " s is behind the filter's time ", std::to_string(tl_.stateTime() * 1e-9),
                   " s: not fused (is the input the synchronizer's ordered stream?)");
      return;
    }
    if (t == tl_.stateTime() && pending_.empty()) {
      apply(p);
      return;
    }
    pending_.push_back(std::move(p));
  }
  void apply(const Pending& p) {
    if (p.is_mag)
      onMag(p.t, p.m);
    else if (p.raw)
      onGnssRaw(p.t, *p.raw);
    else
      onGnss(p.t, p.g);
  }

  // The IMU driver publishes each sample's covariance (its noise density squared times its
  // rate); this filter's process noise comes from its own parameters. Two descriptions of one
  // sensor that disagree by more than 2x mean one is wrong (the multicopter ran with the
  // defaults, half and a third of its IMU's noise, and was overconfident): after 200 samples the
  // density the driver implies at the measured rate is compared with this filter's, warned once.
  // The IMU noise check (nav::ImuNoiseCheck): this filter's densities against the ones the
  // samples' covariance implies, once, after 200 samples.
  void checkImuNoise(int64_t t, const msg::Imu& m) {
    const auto v =
        noise_check_->add(t, m.angular_rate_covariance()[0], m.specific_force_covariance()[0]);
    if (!v) return;
    const nav::InsNoise& own = ekf_->config().noise;
    const double mine[2] = {own.gyro_noise_density, own.accel_noise_density};
    const char* what[2] = {"gyro", "accelerometer"};
    const char* param[2] = {"gyro_noise_density_dps_rthz", "accel_noise_density_mps2_rthz"};
    const double unit[2] = {kDeg, 1.0};
    const char* unit_name[2] = {"deg/s/rtHz", "m/s^2/rtHz"};
    for (int i = 0; i < 2; ++i) {
      if (!v->mismatch[i]) continue;
      ++counter("imu_noise_mismatch");
      log().warn("the IMU's ", what[i], " noise: its samples' covariance says ",
                 v->implied_density[i] / unit[i], " ", unit_name[i], " at the measured ",
                 v->rate_hz, " Hz, this filter assumes ", mine[i] / unit[i], " (", v->ratio[i],
                 "x): one of the two descriptions of the sensor is wrong; set ", param[i],
                 " of the imu driver (with its nominal_rate_hz) and of this filter to the "
                 "sensor's (`fusion allan` measures it)");
    }
  }

  bool onImu(int64_t t, const msg::Imu& m) {
    const nav::InertialSample s{vec(m.angular_rate_radps()), vec(m.specific_force_mps2())};
    if (!s.w_ib_b.allFinite() || !s.f_b.allFinite()) {
      ++counter("imu_rejected");
      return true;
    }
    checkImuNoise(t, m);
    if (first_imu_t_ == kNone) {
      first_imu_t_ = t;
      next_publish_ = nav::gridCeil(t, publish_ns_);
    }
    if (!ekf_->initialized()) {
      align(t, s);
      return true;
    }
    if (t != tl_.imuTime()) {  // (equal: the sample the filter stopped in, resumed)
      const int64_t dt_ns = t - tl_.imuTime();
      if (dt_ns <= 0) {
        ++counter("imu_rejected_backwards");
        return true;
      }
      const double dt = static_cast<double>(dt_ns) * 1e-9;
      const bool gap = dt > max_imu_gap_s_;
      if (gap) {
        ++counter("imu_gaps");

        log().warn("IMU gap of ", dt, " s before t = ", std::to_string(t * 1e-9),
                   " s: bridged with the last sample, covariance opened for unmeasured motion");
        publishStatus(tl_.stateTime(), 1, "imu gap of " + std::to_string(dt) + " s bridged");
        if (ekf_->addUnmeasuredMotion(dt, params().getDouble("imu_gap_accel_std_mps2"),
                                      params().getDouble("imu_gap_rate_std_dps") * kDeg) !=
            estimation::Status::kOk)
          ++counter("predict_failed");
      }
      tl_.pushImu(t, s, gap);
    }
    if (!advance(t)) return false;
    checkSilentAiding(t);  // after the events before t, so health stays in stamp order
    return true;
  }

  // Runs every event up to the newest IMU sample t_k in time order -- measurements at their
  // stamps, then the constraint and the publication on their exact grid times -- with the state
  // propagated to each event's instant. A grid time equal to t_k waits for the stream to pass it
  // (a measurement stamped t_k may still come). False: stopped at a master grid time, waiting.
  bool advance(int64_t t_k) {
    for (;;) {
      const int64_t tm = pending_.empty() ? kNever : pending_.front().t;
      const int64_t tg = use_nhc_ ? std::min(next_publish_, next_nhc_) : next_publish_;
      if (tm <= t_k && tm <= tg) {
        propagateTo(tm);
        apply(pending_.front());
        pending_.pop_front();
        continue;
      }
      if (tg >= t_k) break;
      propagateTo(tg);
      if (use_nhc_ && next_nhc_ == tg) {
        recordBegin(tg);
        report(tg, "nhc", ekf_->updateNonHolonomic(nhc_sigma_, nhc_vertical_sigma_));
        recordEnd(tg, false);
        next_nhc_ += nhc_ns_;
      }
      if (next_publish_ == tg) {
        publish(tg);
        next_publish_ += publish_ns_;
        if (waitForMaster(tg)) return false;
      }
    }
    propagateTo(t_k);
    return true;
  }
  void propagateTo(int64_t t) {
    const Vec3 v0 = ekf_->state().v_n;
    if (tl_.propagate(*ekf_, t) != estimation::Status::kOk) ++counter("predict_failed");
    if (vel_delay_ns_ > 0) motion_.add(t, ekf_->state().v_n - v0);  // propagation only
  }

  // Before alignment: markers on the publication grid, and the alignment (core/nav/alignment).
  // Aligned at rest at this sample: the timeline starts at it (the next sample is the first one
  // propagated).
  void align(int64_t t, const nav::InertialSample& s) {
    publishMarkersUpTo(t);
    if (align_->addImu(t, s))
      startFromAlignment(s);
    else
      warnNotAligned(t);
    prev_ = s;
  }
  // The filter starts from the alignment's state, at its instant, with `held` the IMU sample the
  // interval from there begins with.
  void startFromAlignment(const nav::InertialSample& held) {
    const nav::AlignmentResult& r = align_->result();
    nav::InsInitialSigma sd = ekf_->config().initial;
    sd.tilt_rad = r.tilt_sigma_rad;
    sd.heading_rad = r.heading_sigma_rad;
    ekf_->initialize(r.state, r.gyro_bias, Vec3::Zero(), sd);
    if (r.mag) {
      field_test_.setReference(r.mag->field_norm, r.mag->inclination_rad);
      logMagReference();
    }
    log().info("aligned at t = ", std::to_string(r.t_ns * 1e-9), " s ", r.how);
    publishMarkersUpTo(r.t_ns);
    tl_.start(r.t_ns, held);
    motion_.clear();
    next_nhc_ = nav::gridCeil(r.t_ns + 1, nhc_ns_);
    clearProblem("not aligned");
  }

  // Markers for the grid times before t (one at t waits, as an estimate would, for the stream to
  // pass it: the filter may align at t). A hole in the stamps longer than kMaxMarkerHoleNs (a
  // wrapped or corrupt clock, two logs replayed back to back) gets no marker per grid time -- at
  // 10 Hz a jump of a day would be 864,000 of them, minutes of publishing -- but one count and a
  // warning: a reader sees the stream pass the hole at once.
  void publishMarkersUpTo(int64_t t) {
    if (t - next_publish_ > kMaxMarkerHoleNs) {
      const int64_t skipped = (t - next_publish_) / publish_ns_;
      counter("markers_skipped_time_jump") += skipped;
      log().warn("IMU stamps jumped ", std::to_string((t - next_publish_) * 1e-9),
                 " s ahead before alignment (t = ", std::to_string(next_publish_ * 1e-9), " -> ",
                 std::to_string(t * 1e-9), " s): no \"no estimate\" marker for the ", skipped,
                 " grid times in between (check the IMU's clock)");
      next_publish_ = nav::gridCeil(t, publish_ns_);
    }
    for (; next_publish_ < t; next_publish_ += publish_ns_) {
      msg::NavState m;
      fillNoEstimate(m, next_publish_, name());
      nav_.publish(m);
    }
  }

  // While the filter is not aligned: a warning every minute of IMU data from 30 s past the window
  // it needs.
  void warnNotAligned(int64_t t) {
    if (t - first_imu_t_ < alignment_ns_ + 30'000'000'000 + next_align_warn_ns_) return;
    next_align_warn_ns_ += 60'000'000'000;
    setProblem("not aligned",
               "not aligned after " + std::to_string(std::llround((t - first_imu_t_) * 1e-9)) +
                   " s of IMU data: " + align_->whyNot() + "; no estimate is published until then");
  }
  // Fusion-reset mode: after publishing a master grid time the filter waits for the master's
  // command for it, so a reset is applied at the instant it was computed for, and every later
  // output contains it whatever the delivery timing. True: now waiting.
  bool waitForMaster(int64_t t) {
    if (master_period_ns_ == 0 || master_presumed_dead_ || t % master_period_ns_ != 0) return false;
    if (early_ && early_->header().stamp_ns() == t) {  // the command came before the state did
      const msg::FusionCommand c = *early_;
      early_.reset();
      applyCommand(c);
      return false;
    }
    awaiting_ = t;
    wait_started_ = std::chrono::steady_clock::now();
    return true;
  }
  void onCommand(const msg::FusionCommand& c) {
    if (!c.target().empty() && c.target() != name()) return;
    const int64_t t = c.header().stamp_ns();
    if (master_presumed_dead_) {
      master_presumed_dead_ = false;
      log().info("the master's commands are back (t = ", std::to_string(t * 1e-9), " s)");
    }
    if (master_period_ns_ == 0) {
      if (c.mode() == 1 && ++counter("reset_refused_no_fusion_reset_master") <= 5)
        log().warn("reset from ", c.header().source(), " for t = ", std::to_string(t * 1e-9),
                   " s refused: no integration_filter in fusion_reset mode lists this filter in "
                   "the launch file");
      return;
    }
    if (t == awaiting_) {
      applyCommand(c);
      awaiting_ = kNone;
      drain();
      return;
    }
    if (ekf_->initialized() && t > tl_.stateTime()) {
      early_ = c;  // the master decided t before this filter published it (it was presumed dead)
      return;
    }
    if (c.mode() == 1 && awaiting_ == kNone && ekf_->initialized()) {
      ++counter("reset_refused_not_at_its_time");
      if (++late_logged_ <= 10)
        log().warn("reset for t = ", std::to_string(t * 1e-9),
                   " s refused: the filter is at t = ", std::to_string(tl_.stateTime() * 1e-9),
                   " s (it did not wait for that time)");
    }
  }
  // The wall-clock bound of the wait: a master that sends nothing is presumed dead, and the filter
  // goes on without resets until a command comes again.
  void checkWait() {
    if (awaiting_ == kNone) return;
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wait_started_).count();
    if (waited < reset_timeout_s_) return;
    ++counter("master_wait_timeouts");
    log().warn("no command from the master for t = ", std::to_string(awaiting_ * 1e-9), " s after ",
               waited,
               " s of wall time: going on without resets until one comes (is the "
               "master running?)");
    master_presumed_dead_ = true;
    awaiting_ = kNone;
    drain();
  }

  void onMag(int64_t t, const Vec3& m_b) {
    const double norm = m_b.norm();
    if (!m_b.allFinite() || !field_test_.inBounds(norm)) {
      ++counter("mag_rejected_disturbed");
      return;
    }
    if (!ekf_->initialized()) {
      align_->addMag(t, m_b);
      return;
    }
    if (!use_mag_) return;
    const nav::EulerZYX e = nav::eulerFromQuaternion(ekf_->state().q_nb);
    nav::CompassSolution cs;
    if (nav::headingFromTilt({e.roll, e.pitch}, m_b, declination_, cs) != estimation::Status::kOk) {
      ++counter("mag_rejected_disturbed");
      return;
    }
    // Disturbance: the field's magnitude or inclination off the reference (learnt at alignment,
    // or from the first 50 samples after it): a new hard iron, a ferrous load, a current.
    switch (field_test_.test(t, cs.field_norm, cs.inclination_rad)) {
      case nav::MagneticVerdict::kLearning:
        if (field_test_.hasReference()) logMagReference();
        return;
      case nav::MagneticVerdict::kDisturbed:
        ++counter("mag_rejected_disturbed");
        return;  // not heard: a lasting disturbance is reported like a silent sensor
      case nav::MagneticVerdict::kClean:
        break;
    }
    const double ref_norm = field_test_.referenceField();
    const double ref_incl = field_test_.referenceInclinationRad();
    recordBegin(t);
    // The Jacobian's field is the reference (its inclination learnt at alignment), not the
    // sample: see InsEkf::updateMagneticHeading.
    const double ci = std::cos(ref_incl);
    const Vec3 field_n = ref_norm * Vec3(ci * std::cos(declination_), ci * std::sin(declination_),
                                         std::sin(ref_incl));
    const auto r = ekf_->updateMagneticHeading(cs.heading_rad, mag_var_, field_n);
    recordEnd(t, false);
    if (r.accepted) aidingHeard(t, kMag);
    report(t, "mag", r);
  }

  void logMagReference() {
    log().info("magnetometer reference: field ", field_test_.referenceField(), ", inclination ",
               field_test_.referenceInclinationRad() / kDeg, " deg");
  }

  void onGnss(int64_t t, const msg::GnssFix& g) {
    const nav::wgs84::Geodetic pos = nav::wgs84::fromDegrees(g.lat_deg(), g.lon_deg(), g.alt_m());
    Mat3 Rp = mat(g.position_covariance_ned());
    for (int i = 0; i < 3; ++i)
      Rp(i, i) = std::max(Rp(i, i), pos_floor_ * pos_floor_);
    if (!std::isfinite(pos.lat_rad) || !Rp.allFinite()) {
      ++counter("gnss_rejected_invalid");
      return;
    }
    if (!ekf_->initialized()) {
      // Position, and motion: a moving fix is not still; gnss_course aligns on a fast one.
      Mat3 Rv = mat(g.velocity_covariance_ned());
      for (int i = 0; i < 3; ++i)
        Rv(i, i) = std::max(Rv(i, i), vel_floor_ * vel_floor_);
      if (align_->addGnss(t, pos, vec(g.velocity_ned_mps()), Rv)) startFromAlignment(prev_);
      return;
    }
    if (!use_gnss_) return;
    // Frozen receiver: the very same position again while this filter says the vehicle moves.
    if (frozen_.frozen(g.lat_deg(), g.lon_deg(), g.alt_m(), ekf_->state().v_n.norm())) {
      ++counter("gnss_rejected_frozen");
      ++rejected_;
      return;
    }
    recordBegin(t);  // position and velocity: one smoother record
    const auto rp = ekf_->updatePosition(pos, Rp);
    if (rp.accepted) aidingHeard(t, kGnss);
    report(t, "gnss_pos", rp);
    Vec3 v = vec(g.velocity_ned_mps());
    Mat3 Rv = mat(g.velocity_covariance_ned());
    for (int i = 0; i < 3; ++i)
      Rv(i, i) = std::max(Rv(i, i), vel_floor_ * vel_floor_);
    bool use_v = v.allFinite();
    if (use_v && vel_delay_ns_ > 0) {  // the velocity of t - delay, moved to t by the INS
      const auto dv = motion_.velocityChange(t - vel_delay_ns_, t);
      if (dv)
        v += *dv;
      else
        ++counter("gnss_vel_skipped_delay_unknown");  // the filter started less than a delay ago
      use_v = dv.has_value();
    }
    if (use_v) report(t, "gnss_vel", ekf_->updateVelocity(v, Rv));
    recordEnd(t, false);
  }

  // Tightly coupled: every satellite with a pseudorange and a variance, corrected with the
  // satellite's clock, TGD and the driver's modelled atmosphere, fused one by one with the
  // receiver clock (core/gnss/tight_coupling). Before alignment raw epochs are not used (the
  // alignment takes fixes: give the synchronizer the receiver's gnss stream too).
  void onGnssRaw(int64_t t, const msg::GnssRaw& raw) {
    if (!ekf_->initialized() || !use_raw_) return;
    std::vector<gnss::RangeObservation> obs;
    for (const auto& sat : raw.satellites()) {
      if (!std::isfinite(sat.pseudorange_m()) || !(sat.pseudorange_variance_m2() > 0)) continue;
      obs.push_back(gnss::correctedObservation(
          sat.prn(), sat.pseudorange_m(), sat.pseudorange_variance_m2() * raw_scale_,
          sat.range_rate_mps(), sat.range_rate_variance_m2ps2() * raw_scale_,
          vec(sat.sat_position_ecef_m()), vec(sat.sat_velocity_ecef_mps()), sat.sat_clock_bias_m(),
          sat.sat_clock_drift_mps(), sat.group_delay_m(), sat.ionosphere_m(), sat.troposphere_m()));
    }
    ++counter("gnss_raw_epochs");
    recordBegin(t);
    const gnss::TightCouplingResult r = gnss::fuseRanges(*ekf_, obs, tc_);
    recordEnd(t, false);
    counter("gnss_raw_pseudorange_accepted") += r.pseudoranges_used;
    counter("gnss_raw_pseudorange_rejected") += r.pseudoranges_rejected;
    counter("gnss_raw_range_rate_accepted") += r.range_rates_used;
    counter("gnss_raw_range_rate_rejected") += r.range_rates_rejected;
    counter("gnss_raw_below_mask") += r.below_mask;
    accepted_ += static_cast<uint64_t>(r.pseudoranges_used + r.range_rates_used);
    rejected_ += static_cast<uint64_t>(r.pseudoranges_rejected + r.range_rates_rejected);
    if (r.clock_started)
      log().info("gnss_raw: receiver clock started at t = ", std::to_string(t * 1e-9), " s: bias ",
                 ekf_->receiverClock()(0), " m, drift ", ekf_->receiverClock()(1), " m/s");
    if (r.clock_jump) {
      ++counter("gnss_raw_clock_jumps");
      log().warn("gnss_raw: receiver clock jump at t = ", std::to_string(t * 1e-9),
                 " s: every residual agreed on one offset; clock re-started at ",
                 ekf_->receiverClock()(0), " m");
    }
    if (r.reset) {
      ++recentred_;
      ++counter("gnss_raw_resets");
      log().warn("gnss_raw: ", ekf_->config().max_consecutive_rejections,
                 " rejections in a row at t = ", std::to_string(t * 1e-9),
                 " s: re-centred on the measurement");
    }
    if (r.pseudoranges_used > 0) aidingHeard(t, kGnssRaw);
    nav::MeasurementResult summary;
    summary.accepted = r.pseudoranges_used > 0;
    summary.nis = r.max_nis;
    summary.dof = 1;
    std::ostringstream d;
    d << "gnss_raw: " << r.pseudoranges_used << " pseudoranges and " << r.range_rates_used
      << " range rates fused, " << r.pseudoranges_rejected + r.range_rates_rejected << " rejected, "
      << r.below_mask << " below the mask (largest NIS " << r.max_nis << ")";
    publishStatus(t, summary.accepted ? 0 : 1, d.str(), &summary);
  }

  // Smoother records (smoother_file): the estimate before and after an epoch's updates, and the
  // transition since the previous record.
  void recordBegin(int64_t t) {
    if (!rts_) return;
    rec_.prior = nav::estimateOf(*ekf_, t);
    rec_.phi = ekf_->takeTransition();
  }
  void recordEnd(int64_t t, bool output) {
    if (!rts_) return;
    rec_.posterior = nav::estimateOf(*ekf_, t);
    rec_.output = output;
    rts_->write(rec_);
  }

  void report(int64_t t, const std::string& what, const nav::MeasurementResult& r) {
    if (r.accepted)
      ++accepted_;
    else
      ++rejected_;
    if (r.faded > 0) {
      ++counter(what + "_reacquired_faded");
      log().info(what, " re-acquired at t = ", std::to_string(t * 1e-9),
                 " s: innovation beyond the dead-reckoned covariance, covariance scaled by ",
                 r.faded, " and the fix taken");
    }
    if (r.reset) {
      ++recentred_;
      ++counter(what + "_resets");
      log().warn(what, ": ",
                 what == "mag" ? ekf_->config().heading_rejections_to_reset
                               : ekf_->config().max_consecutive_rejections,
                 " rejections in a row at t = ", std::to_string(t * 1e-9),
                 " s: re-centred on the measurement");
    }
    ++counter(what + (r.accepted ? "_accepted" : "_rejected"));
    publishStatus(
        t, r.accepted ? 0 : 1,
        what + (r.accepted ? "" : std::string(" rejected: ") + estimation::toString(r.status)), &r);
  }

  // One FilterHealth sample: an update's decision (r) or an event (a silent sensor, a gap).
  void publishStatus(int64_t t, uint8_t status, const std::string& detail,
                     const nav::MeasurementResult* r = nullptr) {
    msg::FilterHealth h;
    h.header().stamp_ns(t);
    h.instance(name());
    h.status(status);
    h.nis(r ? r->nis : 0.0);
    h.nis_dof(r ? static_cast<uint32_t>(r->dof) : 0u);
    h.last_accepted(r && r->accepted);
    h.accepted(accepted_);
    h.rejected(rejected_);
    h.isolated(0);
    h.detail(detail);
    h.cpu_s(cpuSeconds());
    health_.publish(h);
  }

  // Silent aiding: a sensor this filter uses that has not given an accepted update for
  // aiding_timeout_s of IMU time (no samples, or all disturbed, frozen or gated out) is reported
  // (health, heartbeat, log) once, and again when it is back.
  void checkSilentAiding(int64_t t) {
    const bool used[] = {use_gnss_, use_raw_, use_mag_};
    for (int k = 0; k < kAidingSensors; ++k) {
      Aiding& a = aiding_[k];
      if (!used[k] || !a.monitor.check(t)) continue;
      if (k == kGnss) ekf_->armReacquisition();
      ++counter(std::string(a.name) + "_silent");
      const std::string m = std::string(a.name) + " silent: no usable sample since t = " +
                            std::to_string(a.monitor.lastHeardNs() * 1e-9) +
                            " s (none arrived, or all failed their checks); dead reckoning";
      log().warn(m);
      publishStatus(t, 1, m);
      updateHeartbeatHealth();
    }
  }
  void aidingHeard(int64_t t, int k) {
    Aiding& a = aiding_[k];
    const int64_t last = a.monitor.lastHeardNs();
    if (a.monitor.heard(t)) {
      log().info(a.name, " back at t = ", std::to_string(t * 1e-9), " s after ", (t - last) * 1e-9,
                 " s");
      publishStatus(t, 0, std::string(a.name) + " back");
      updateHeartbeatHealth();
    }
  }
  void updateHeartbeatHealth() {
    std::string m;
    for (const auto& a : aiding_)
      if (a.monitor.silent()) m += std::string(a.name) + " silent ";
    if (m.empty())
      setHealth(runtime::HealthStatus::kOk, "");
    else
      setHealth(runtime::HealthStatus::kDegraded, m + "(dead reckoning)");
  }

  void publish(int64_t t) {
    recordBegin(t);
    recordEnd(t, true);
    msg::NavState m;
    fillNavState(m, t, name(), resets_, ekf_->state(), ekf_->gyroBias(), ekf_->accelBias(),
                 ekf_->covariance(), recentred_);
    nav_.publish(m);
  }

  // The master's command for the grid time this filter waits at (its state is exactly there):
  // a fusion reset (x_f, and this filter's share of P_f: P_f / beta), or "none".
  void applyCommand(const msg::FusionCommand& c) {
    if (c.mode() != 1) return;
    NavEstimate f;
    const std::string wrong = readFusionReset(c, &f);
    if (!wrong.empty()) {
      if (++counter("reset_rejected") <= 5)
        log().warn("fusion reset for t = " + std::to_string(c.header().stamp_ns() * 1e-9) +
                   " s refused: " + wrong + " (counted as reset_rejected)");
      return;
    }
    const int64_t t = c.header().stamp_ns();
    recordBegin(t);
    const auto st = ekf_->reset(f.s, f.bg, f.ba, f.P / ekf_->beta());
    recordEnd(t, false);
    if (st == estimation::Status::kOk) {
      ++resets_;
      ++counter("fusion_resets");
    } else {
      ++counter("reset_rejected");
    }
  }

  std::optional<nav::InsEkf> ekf_;
  std::unique_ptr<runlog::SmootherWriter> rts_;
  nav::SmootherRecord rec_;
  runtime::Publisher<msg::NavState> nav_;
  runtime::Publisher<msg::FilterHealth> health_;
  bool use_gnss_ = false, use_mag_ = false, heading_from_mag_ = true;
  bool use_raw_ = false;
  gnss::TightCouplingConfig tc_;
  double raw_scale_ = 1.0;
  std::optional<nav::Alignment> align_;
  int64_t alignment_ns_ = 0, publish_ns_ = 0, next_publish_ = 0;
  nav::InertialSample prev_;             // the last IMU sample before alignment
  nav::InsTimeline tl_;                  // after alignment: the state's instant between IMU samples
  std::deque<Pending> pending_;          // aiding samples ahead of the state, in stamp order
  std::deque<msg::SyncedSample> inbox_;  // input held while waiting for the master
  static constexpr int64_t kNone = INT64_MIN, kNever = INT64_MAX;
  int64_t first_imu_t_ = kNone, awaiting_ = kNone, master_period_ns_ = 0;
  int64_t next_align_warn_ns_ = 0;
  static constexpr int64_t kMaxMarkerHoleNs = 60'000'000'000;  // publishMarkersUpTo
  std::chrono::steady_clock::time_point wait_started_;
  double reset_timeout_s_ = 5;
  bool master_presumed_dead_ = false;
  std::optional<msg::FusionCommand> early_;
  bool rejoin_ = false;  // rejoining a running vehicle, not started yet
  int64_t rejoin_window_ns_ = 0;
  std::deque<msg::SyncedSample> rejoin_buf_;  // the sensor stream kept while rejoining
  std::optional<NavEstimate> rejoin_fused_;   // the newest fused estimate not used yet
  int late_logged_ = 0;
  double declination_ = 0, mag_var_ = 0;
  nav::MagneticDisturbance field_test_;  // bounds, and the reference field with its tolerances
  uint64_t accepted_ = 0, rejected_ = 0;
  uint32_t resets_ = 0, recentred_ = 0;
  bool ran_ = false;                 // start() was called: the node started
  std::atomic<bool> settled_{true};  // noteSettled(): for the node's main thread
  nav::FrozenFixCheck frozen_;
  double nhc_sigma_ = 0.1, nhc_vertical_sigma_ = 0.1;
  bool use_nhc_ = false;
  double pos_floor_ = 0, vel_floor_ = 0;
  int64_t vel_delay_ns_ = 0;
  std::optional<nav::ImuNoiseCheck> noise_check_;
  nav::MotionHistory motion_{2'000'000'000};  // > the largest gnss_velocity_delay_s
  int64_t nhc_ns_ = 0, next_nhc_ = 0;
  // Silent aiding (checkSilentAiding), one monitor per aiding sensor, in the order of the health
  // message.
  static constexpr int kGnss = 0, kGnssRaw = 1, kMag = 2, kAidingSensors = 3;
  struct Aiding {
    const char* name;
    nav::AidingMonitor monitor;
  };
  Aiding aiding_[kAidingSensors] = {{"gnss", nav::AidingMonitor()},
                                    {"gnss_raw", nav::AidingMonitor()},
                                    {"mag", nav::AidingMonitor()}};
  double max_imu_gap_s_ = 0.1;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::InsFilter;
FUSION_REGISTER_COMPONENT("ins_filter", InsFilter)
