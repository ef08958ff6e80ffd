// nav_now: the fused navigation state at IMU rate and IMU latency (core/nav OutputPredictor).
// Every IMU sample, straight from the driver (no synchronizer in between, so no waiting for the
// GNSS watermark), advances the latest fused estimate (the master's, delayed) to the sample's
// time; every new fused estimate is re-propagated from its own stamp through the buffered IMU
// samples. Publishes one NavState per IMU sample: an estimate with its covariance, or, before
// the first fused estimate, a "no estimate" marker (status 1).
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <optional>

#include "../common/imu_noise.hpp"
#include "../common/nav_state.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/estimation/status.hpp"
#include "fusion/nav/output_predictor.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/time/stream_time.hpp"
#include "nav_now_spec.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

class NavNow : public runtime::Component {
 public:
  static ComponentSpec describe() { return nav_now::describe(); }

  void configure() override {
    const auto& p = params();
    const runtime::Params* filter =
        nav_now::fusedFilterParams(launchConfig(), name(), &filter_name_);
    auto noise = [&](const char* key) -> double {
      const auto& self = launchConfig().components.at(name());
      const bool dflt = self.param_is_default.count(key) && self.param_is_default.at(key);
      return dflt && filter ? filter->getDouble(key) : p.getDouble(key);
    };
    nav::OutputPredictorConfig c;
    c.ekf.noise = imuNoise(noise);
    c.buffer_s = p.getDouble("buffer_s");
    c.smoothing_tau_s = p.getDouble("smoothing_tau_s");
    c.max_gap_s = p.getDouble("max_gap_ms") * 1e-3;
    c.max_span_s = std::max(p.getDouble("max_span_s"), c.max_gap_s);
    predictor_.emplace(c);
    // Each stream's time is corroborated by the other's: a stamp that jumps ahead of its own
    // stream waits for the other to come near it, and a far-future one is refused.
    time::StreamTimeConfig st;
    st.max_lead_ns = std::llround(p.getDouble("jump_lead_s") * 1e9);
    st.max_future_ns = std::max<int64_t>(st.max_lead_ns, std::llround(c.buffer_s * 1e9)) * 3;
    imu_time_.emplace(st);
    fused_time_.emplace(st);
    offset_ns_ = std::llround(nav_now::imuClockOffset(launchConfig(), name()) * 1e9);
    no_fused_ns_ = std::llround(p.getDouble("no_fused_warning_s") * 1e9);
    const auto* imu_in = launchConfig().components.at(name()).topic("imu");
    paced_ = imu_in && runtime::dataPaced(launchConfig(), imu_in->topic);
    latency_ns_ = std::llround(p.getDouble("replay_latency_s") * 1e9);
    if (paced_)
      log().info("data-paced replay: a fused estimate stamped T is applied at IMU time T + ",
                 p.getDouble("replay_latency_s"), " s");
    if (filter) log().info("IMU noise of ", filter_name_, " (parameters left at their defaults)");
    out_ = advertise<msg::NavState>("nav");
    subscribe<msg::Imu>("imu", [this](const msg::Imu& m) { onImu(m); });
    subscribe<msg::NavState>("fused", [this](const msg::NavState& m) { onFusedStamp(m); });
    every(1.0, [this] { report(); });
  }

  void start() override { ran_ = true; }
  void stop() override {
    std::vector<time::StreamTime<ImuSample>::Sample> imu;
    imu_time_->end(fusedTime(), imu);  // held jumps nothing confirmed: refused
    std::vector<time::StreamTime<msg::NavState>::Sample> fused;
    fused_time_->end(timeOf(*imu_time_), fused);
    report();
    if (!ran_) return;
    if (counter("published") == 0 && counter("imu") > 0) {
      const auto& c = predictor_->counters();
      char why[400];
      std::snprintf(
          why, sizeof why,
          "%lld IMU sample(s) up to t = %.3f s; fused estimates: %lld received, %lld "
          "applied, %lld newer than every IMU sample, %lld older than buffer_s, %lld "
          "invalid, %lld no-estimate markers",
          static_cast<long long>(counter("imu")),
          last_t_ == kNone ? 0.0 : static_cast<double>(last_t_) * 1e-9,
          static_cast<long long>(fused_received_), static_cast<long long>(c.fused_applied),
          static_cast<long long>(c.fused_pending), static_cast<long long>(c.fused_too_old),
          static_cast<long long>(counter("fused_invalid")),  // report() added c.fused_invalid
          static_cast<long long>(fused_markers_));
      setProblem("no fused estimate",
                 std::string("never published a state: no usable fused estimate arrived (is "
                             "`fused` the master's nav topic, and did the master publish?): ") +
                     why);
    }
  }

 private:
  // The end of the fused stream (its writer is gone): the held IMU samples go on without it.
  void onTopicEvent(const std::string& role, const runtime::TopicEvent& e) override {
    Component::onTopicEvent(role, e);
    if (role == "fused" && e.kind == runtime::TopicEvent::Kind::kUnmatched && e.total == 0) {
      fused_ended_ = true;
      drain();
    }
  }

  // The fused stream's time, judged against the IMU's (stream_time.hpp).
  void onFusedStamp(const msg::NavState& m) {
    std::vector<time::StreamTime<msg::NavState>::Sample> out;
    fused_time_->push(m.header().stamp_ns(), m, imuTime(), out);
    for (const auto& f : out)
      onFused(f.value);
    std::vector<time::StreamTime<ImuSample>::Sample> imu;
    imu_time_->corroborate(fusedTime(), imu);
    for (const auto& i : imu)
      onImuSample(i.t_ns, i.value);
  }
  // The fused stream's time, for the IMU's jumps; none once that stream ended.
  int64_t fusedTime() const {
    return fused_ended_ || fused_time_->held() > 0 ? time::StreamTime<ImuSample>::kUnknown
                                                   : timeOf(*fused_time_);
  }
  int64_t imuTime() const {
    return imu_time_->held() > 0 ? time::StreamTime<msg::NavState>::kUnknown : timeOf(*imu_time_);
  }
  template <class T>
  static int64_t timeOf(const time::StreamTime<T>& s) {
    return s.hasTime() ? s.time() : time::StreamTime<T>::kUnknown;
  }

  void onFused(const msg::NavState& m) {
    const int64_t stamp = m.header().stamp_ns();
    if (fused_wm_ == kNone || stamp > fused_wm_) fused_wm_ = stamp;
    fused_ended_ = false;
    ++fused_received_;
    if (m.status() != 0) {  // a "no estimate" marker: only the watermark moves
      ++fused_markers_;
      drain();
      return;
    }
    nav::NavEstimate e;
    if (!readNavState(m, &e)) {
      ++counter("fused_invalid");
      return;
    }
    e.t_ns = stamp;
    if (paced_) {
      fused_.push_back(e);
      drain();
      return;
    }
    take(e);
  }

  // Data-paced: an IMU sample at t is used once the fused stream has passed t - latency (so
  // every fused estimate to be applied before it is known), the fused estimates stamped
  // T <= t - latency being applied first.
  void drain() {
    while (!held_.empty() &&
           (fused_ended_ || (fused_wm_ != kNone && held_.front().t - latency_ns_ <= fused_wm_))) {
      const Held h = held_.front();
      held_.pop_front();
      while (!fused_.empty() && fused_.front().t_ns + latency_ns_ <= h.t) {
        take(fused_.front());
        fused_.pop_front();
      }
      process(h.t, h.s);
    }
    counter("imu_held") = static_cast<int64_t>(held_.size());
  }

  void take(const nav::NavEstimate& e) {
    using T = nav::OutputPredictor::Take;
    const T r = predictor_->pushFused(e);
    if (r == T::kTooOld && ++too_old_logged_ <= 10)
      log().warn("fused estimate t = ", std::to_string(e.t_ns * 1e-9), " s is older than the ",
                 params().getDouble("buffer_s"),
                 " s of IMU kept (newest IMU t = ", std::to_string(predictor_->imuTime() * 1e-9),
                 " s): not used; raise buffer_s");
  }

  void onImu(const msg::Imu& m) {
    const nav::InertialSample s{vec(m.angular_rate_radps()), vec(m.specific_force_mps2())};
    if (!s.w_ib_b.allFinite() || !s.f_b.allFinite()) {
      ++counter("imu_rejected");
      return;
    }
    const int64_t t = m.header().stamp_ns() + offset_ns_;
    std::vector<time::StreamTime<ImuSample>::Sample> out;
    imu_time_->push(t, s, fusedTime(), out);
    for (const auto& i : out)
      onImuSample(i.t_ns, i.value);
    std::vector<time::StreamTime<msg::NavState>::Sample> fused;
    fused_time_->corroborate(imuTime(), fused);
    for (const auto& f : fused)
      onFused(f.value);
  }

  void onImuSample(int64_t t, const nav::InertialSample& s) {
    ++counter("imu");
    if (paced_) {
      held_.push_back({t, s});
      drain();
      // Waiting for a fused stream that does not come: a problem while it lasts.
      if (!had_output_ && !held_.empty() && held_.back().t - held_.front().t >= no_fused_ns_)
        setProblem("no fused estimate", noFusedText());
      return;
    }
    process(t, s);
  }

  void process(int64_t t, const nav::InertialSample& s) {
    if (first_imu_ns_ == kNone) first_imu_ns_ = t;
    msg::NavState out;
    if (predictor_->pushImu(t, s)) {
      const nav::NavEstimate e = predictor_->output();
      fillNavState(out, t, name(), 0, e.s, e.bg, e.ba, e.P);
      ++counter("published");
      if (!had_output_) {
        had_output_ = true;
        clearProblem("no fused estimate");
        log().info("first state at t = ", std::to_string(t * 1e-9),
                   " s (fused estimate of t = ", std::to_string(predictor_->fusedTime() * 1e-9),
                   " s)");
      }
    } else {
      if (t <= last_t_) return;  // out of order: counted by the predictor, nothing to say
      fillNoEstimate(out, t, name());
      ++counter("markers");
      if (!had_output_ && t - first_imu_ns_ >= no_fused_ns_)
        setProblem("no fused estimate", noFusedText());
    }
    last_t_ = t;
    out_.publish(out);
  }

  std::string noFusedText() const {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "no usable fused estimate within no_fused_warning_s = %g s of IMU data: only "
                  "\"no estimate\" markers are published",
                  params().getDouble("no_fused_warning_s"));
    return buf;
  }

  void report() {
    const auto& c = predictor_->counters();
    counter("fused_applied") = static_cast<int64_t>(c.fused_applied);
    counter("fused_pending") = static_cast<int64_t>(c.fused_pending);
    counter("fused_too_old") = static_cast<int64_t>(c.fused_too_old);
    counter("fused_backwards") = static_cast<int64_t>(c.fused_backwards);
    counter("imu_out_of_order") = static_cast<int64_t>(c.imu_out_of_order);
    counter("imu_gaps") = static_cast<int64_t>(c.imu_gaps);
    counter("imu_rejected_span") = static_cast<int64_t>(c.imu_spans_refused);
    counter("imu_rejected_time_jump") = static_cast<int64_t>(imu_time_->counters().refused);
    counter("fused_rejected_time_jump") = static_cast<int64_t>(fused_time_->counters().refused);
    counter("propagation_failures") = static_cast<int64_t>(c.propagation_failures);
    counter("fused_invalid") += static_cast<int64_t>(c.fused_invalid) - invalid_seen_;
    invalid_seen_ = static_cast<int64_t>(c.fused_invalid);
    if (!had_output_)
      setHealth(runtime::HealthStatus::kDegraded, "no fused estimate yet");
    else
      setHealth(runtime::HealthStatus::kOk);
  }

  static constexpr int64_t kNone = std::numeric_limits<int64_t>::min();
  using ImuSample = nav::InertialSample;
  std::optional<time::StreamTime<ImuSample>> imu_time_;
  std::optional<time::StreamTime<msg::NavState>> fused_time_;
  struct Held {
    int64_t t;
    nav::InertialSample s;
  };
  std::deque<Held> held_;               // data-paced: IMU samples waiting for the fused stream
  std::deque<nav::NavEstimate> fused_;  // data-paced: fused estimates waiting for their time
  int64_t fused_wm_ = kNone, latency_ns_ = 0;
  bool paced_ = false, fused_ended_ = false;
  std::optional<nav::OutputPredictor> predictor_;
  runtime::Publisher<msg::NavState> out_;
  std::string filter_name_;
  int64_t offset_ns_ = 0, no_fused_ns_ = 0, first_imu_ns_ = kNone, last_t_ = kNone;
  int64_t invalid_seen_ = 0, fused_received_ = 0, fused_markers_ = 0;
  int too_old_logged_ = 0;
  bool had_output_ = false, ran_ = false;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::NavNow;
FUSION_REGISTER_COMPONENT("nav_now", NavNow)
