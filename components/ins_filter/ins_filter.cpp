// ins_filter: a strapdown INS with an error-state EKF, aided by the sensors named in `aiding`, fed
// by the synchronizer's ordered stream. As a local filter of the federated design it runs with its
// information share `beta` (noise and initial covariance scaled by 1/beta) and accepts fusion
// resets from the master; with every sensor and beta = 1 it is the centralized baseline.
// Every decision is the core unit ins::LocalFilter's (core/ins/local_filter.hpp); this component
// reads its configuration, turns messages into the unit's samples and commands, publishes what it
// gives, and owns the one wall-clock rule (a master silent for master_timeout_s is presumed dead).
// Everything else is driven by sample time, so a replay at any speed and any process layout gives
// the same estimates.
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "../common/nav_state.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/ins/local_filter.hpp"
#include "fusion/runlog/smoother.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "ins_filter_spec.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;

// The message of one synchronized sample as the unit's sample (the first of its lists).
ins::Sample toSample(const msg::SyncedSample& m, double raw_variance_scale) {
  ins::Sample s;
  s.t_ns = m.header().stamp_ns();
  if (!m.imu().empty()) {
    const msg::Imu& i = m.imu()[0];
    s.kind = ins::Sample::Kind::kImu;
    s.imu = nav::InertialSample{vec(i.angular_rate_radps()), vec(i.specific_force_mps2())};
    s.gyro_variance = i.angular_rate_covariance()[0];
    s.accel_variance = i.specific_force_covariance()[0];
  } else if (!m.mag().empty()) {
    s.kind = ins::Sample::Kind::kMag;
    s.mag_uT = vec(m.mag()[0].field_uT());
  } else if (!m.gnss().empty()) {
    const msg::GnssFix& g = m.gnss()[0];
    s.kind = ins::Sample::Kind::kGnss;
    s.fix = ins::GnssFix{g.lat_deg(),
                         g.lon_deg(),
                         g.alt_m(),
                         mat(g.position_covariance_ned()),
                         vec(g.velocity_ned_mps()),
                         mat(g.velocity_covariance_ned())};
  } else if (!m.gnss_raw().empty()) {
    // Every satellite with a pseudorange and a variance, corrected with its clock, TGD and the
    // driver's modelled atmosphere; the variances scaled by raw_variance_scale.
    auto epoch = std::make_shared<ins::RawEpoch>();
    for (const auto& sat : m.gnss_raw()[0].satellites()) {
      if (!std::isfinite(sat.pseudorange_m()) || !(sat.pseudorange_variance_m2() > 0)) continue;
      epoch->push_back(gnss::correctedObservation(
          sat.prn(), sat.pseudorange_m(), sat.pseudorange_variance_m2() * raw_variance_scale,
          sat.range_rate_mps(), sat.range_rate_variance_m2ps2() * raw_variance_scale,
          vec(sat.sat_position_ecef_m()), vec(sat.sat_velocity_ecef_mps()), sat.sat_clock_bias_m(),
          sat.sat_clock_drift_mps(), sat.group_delay_m(), sat.ionosphere_m(), sat.troposphere_m()));
    }
    s.kind = ins::Sample::Kind::kGnssRaw;
    s.raw = std::move(epoch);
  }
  return s;
}

class InsFilter : public runtime::Component, private ins::LocalFilterHost {
 public:
  static ComponentSpec describe() { return ins_filter::describe(); }

  void configure() override {
    const auto& p = params();
    ins::LocalFilterConfig f = ins_filter::filterConfig(p, name());
    raw_scale_ = p.getDouble("raw_variance_scale");
    if (p.getString("heading_source") == "mag" && !f.use_mag)
      log().info("heading_source mag: the magnetometer gives the initial heading only");
    nav_ = advertise<msg::NavState>("nav");
    health_ = advertise<msg::FilterHealth>("health");
    if (const std::string& file = p.getString("smoother_file"); !file.empty()) {
      try {
        rts_ = std::make_unique<runlog::SmootherWriter>(file);
      } catch (const std::exception&) {
        throw estimation::ConfigError(name() + ".parameters.smoother_file", "cannot be written",
                                      file);
      }
      f.smoother_records = true;
    }
    subscribe<msg::SyncedBatch>("in", [this](const msg::SyncedBatch& b) {
      for (const auto& m : b.samples())
        filter_->push(toSample(m, raw_scale_));
      afterCallback();
    });
    if (p.getBool("accept_resets")) {
      subscribe<msg::FusionCommand>("reset", [this](const msg::FusionCommand& m) {
        onCommand(m);
        afterCallback();
      });
      f.master_period_ns = ins_filter::fusionResetMasterPeriod(launchConfig(), name());
      reset_timeout_s_ = p.getDouble("master_timeout_s");
      if (f.master_period_ns > 0)
        every(0.1, [this] {
          checkWait();
          afterCallback();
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
        f.rejoin = true;
        f.rejoin_window_ns = std::llround(p.getDouble("rejoin_window_s") * 1e9);
        subscribeTopic<msg::NavState>(b->topic, b->qos, [this](const msg::NavState& m) {
          NavEstimate e;
          if (readNavState(m, &e)) filter_->fused(e);  // (a marker: nothing fused at that time)
          afterCallback();
        });
        log().info("rejoining the running vehicle: starting from ", masters[0],
                   "'s fused state on ", b->topic, " unless aligned first");
      }
    }
    filter_.emplace(f, static_cast<ins::LocalFilterHost&>(*this));
  }

 private:
  // End-of-run verdicts only for a run that ran: not when the node's start failed (a
  // configuration error).
  void start() override { ran_ = true; }
  void stop() override {
    if (ran_) filter_->endOfRun();
  }
  // Samples held while the filter waits for its master's command at a fusion time: released by
  // the command, or by the wall-clock bound master_timeout_s.
  bool settled() const override { return settled_.load(std::memory_order_relaxed); }
  void afterCallback() {
    const int64_t t = filter_->awaiting();
    if (t != ins::LocalFilter::kNone && t != waiting_for_) {
      waiting_for_ = t;
      wait_started_ = std::chrono::steady_clock::now();
    }
    settled_.store(filter_->settled(), std::memory_order_relaxed);
  }

  void onCommand(const msg::FusionCommand& m) {
    if (!m.target().empty() && m.target() != name()) return;
    ins::Command c;
    c.t_ns = m.header().stamp_ns();
    c.reset = m.mode() == 1;
    c.source = m.header().source();
    if (c.reset) c.invalid = readFusionReset(m, &c.fused);
    filter_->command(c);
  }
  // The wall-clock bound of the wait: a master that sends nothing is presumed dead, and the filter
  // goes on without resets until a command comes again.
  void checkWait() {
    if (filter_->awaiting() == ins::LocalFilter::kNone) return;
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wait_started_).count();
    if (waited < reset_timeout_s_) return;
    ++counter("master_wait_timeouts");
    log().warn("no command from the master for t = ", std::to_string(filter_->awaiting() * 1e-9),
               " s after ", waited,
               " s of wall time: going on without resets until one comes (is the "
               "master running?)");
    filter_->presumeMasterDead();
  }

  // ins::LocalFilterHost
  void estimate(int64_t t) override {
    const nav::InsEkf& ekf = filter_->ekf();
    msg::NavState m;
    fillNavState(m, t, name(), filter_->resets(), ekf.state(), ekf.gyroBias(), ekf.accelBias(),
                 ekf.covariance(), filter_->recentred());
    nav_.publish(m);
  }
  void noEstimate(int64_t t) override {
    msg::NavState m;
    fillNoEstimate(m, t, name());
    nav_.publish(m);
  }
  void status(int64_t t, uint8_t status, const std::string& detail,
              const nav::MeasurementResult* r) override {
    msg::FilterHealth h;
    h.header().stamp_ns(t);
    h.instance(name());
    h.status(status);
    h.nis(r ? r->nis : 0.0);
    h.nis_dof(r ? static_cast<uint32_t>(r->dof) : 0u);
    h.last_accepted(r && r->accepted);
    h.accepted(filter_->accepted());
    h.rejected(filter_->rejected());
    h.isolated(0);
    h.detail(detail);
    h.cpu_s(cpuSeconds());
    health_.publish(h);
  }
  void record(const nav::SmootherRecord& r) override { rts_->write(r); }
  void info(const std::string& text) override { log().info(text); }
  void warn(const std::string& text) override { log().warn(text); }
  int64_t& counter(const std::string& n) override { return Component::counter(n); }
  void setProblem(const std::string& key, const std::string& text) override {
    Component::setProblem(key, text);
  }
  void clearProblem(const std::string& key) override { Component::clearProblem(key); }
  void silentAiding(const std::string& which) override {
    if (which.empty())
      setHealth(runtime::HealthStatus::kOk, "");
    else
      setHealth(runtime::HealthStatus::kDegraded, which + "(dead reckoning)");
  }

  std::optional<ins::LocalFilter> filter_;
  std::unique_ptr<runlog::SmootherWriter> rts_;
  runtime::Publisher<msg::NavState> nav_;
  runtime::Publisher<msg::FilterHealth> health_;
  double raw_scale_ = 1.0, reset_timeout_s_ = 5;
  int64_t waiting_for_ = ins::LocalFilter::kNone;
  std::chrono::steady_clock::time_point wait_started_;
  bool ran_ = false;                 // start() was called: the node started
  std::atomic<bool> settled_{true};  // afterCallback(): for the node's main thread
};

}  // namespace
}  // namespace fusion::components

using fusion::components::InsFilter;
FUSION_REGISTER_COMPONENT("ins_filter", InsFilter)
