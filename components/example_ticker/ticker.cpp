// example_ticker: the documented example of how to write a component.
//
// A component is a class derived from fusion::runtime::Component with
//   1. a static describe() that declares its parameters and topics (the launch-file loader
//      validates every instance against it, and `fusion components` prints it),
//   2. configure(): read parameters, create publishers, subscriptions and timers,
//   3. callbacks that do the work — all of them run on the component's strand, one at a time,
//      so no member needs a lock,
//   4. one FUSION_REGISTER_COMPONENT line.
// Maths belongs in core/; a component only adapts: read config, subscribe, call core, publish.
#include <array>

#include "fusion/runtime/component.hpp"

namespace {

using fusion::runtime::ComponentSpec;
using fusion::runtime::Direction;
using fusion::runtime::ParamSpec;
using fusion::runtime::QosRole;

class Ticker : public fusion::runtime::Component {
 public:
  // (1) The schema: every parameter with type, default, bounds, unit and a one-line description;
  //     every topic with its role, direction, wire type, default name and QoS role.
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "publishes a constant IMU sample at a fixed rate (runtime example and test source)";
    s.params = {
        ParamSpec::Double("rate_hz", 10.0).range(0.1, 10000).withUnit("Hz").doc("publishing rate"),
        ParamSpec::Int("count", 0).range(0, 1e12).doc("stop after this many samples; 0 = never"),
        ParamSpec::DoubleList("angular_rate_radps", {0, 0, 0})
            .size(3)
            .withUnit("rad/s")
            .doc("constant angular rate, body frame"),
        ParamSpec::DoubleList("specific_force_mps2", {0, 0, -9.80665})
            .size(3)
            .withUnit("m/s^2")
            .doc("constant specific force, body frame (level at rest: 0, 0, -g)"),
        ParamSpec::Double("noise_variance", 1e-6)
            .range(0, 1e6)
            .doc("diagonal of the reported covariances, in the squared unit of each"),
    };
    s.topics = {{"out", Direction::kPublish, fusion::runtime::WireTraits<fusion::msg::Imu>::name,
                 "imu", QosRole::kSensor, "the IMU samples"}};
    return s;
  }

  // (2) Parameters are already validated against the schema: no range checks needed here.
  void configure() override {
    const auto& w = params().getDoubleList("angular_rate_radps");
    const auto& f = params().getDoubleList("specific_force_mps2");
    const double var = params().getDouble("noise_variance");
    sample_.angular_rate_radps().x(w[0]);
    sample_.angular_rate_radps().y(w[1]);
    sample_.angular_rate_radps().z(w[2]);
    sample_.specific_force_mps2().x(f[0]);
    sample_.specific_force_mps2().y(f[1]);
    sample_.specific_force_mps2().z(f[2]);
    std::array<double, 9> cov{};
    cov[0] = cov[4] = cov[8] = var;
    sample_.angular_rate_covariance(cov);
    sample_.specific_force_covariance(cov);
    sample_.temperature_c(std::numeric_limits<double>::quiet_NaN());
    sample_.header().frame_id("body");
    limit_ = params().getInt("count");
    out_ = advertise<fusion::msg::Imu>("out");
    timer_ = every(1.0 / params().getDouble("rate_hz"), [this] { tick(); });
  }

 private:
  // (3) A timer callback, on the strand. Stamps carry sample time: here, the runtime clock.
  void tick() {
    if (limit_ > 0 && published_ >= limit_) {
      cancelTimer(timer_);
      return;
    }
    sample_.header().stamp_ns(clock().now_ns());
    if (out_.publish(sample_)) ++published_;
    ++counter("published");
  }

  fusion::msg::Imu sample_;
  fusion::runtime::Publisher<fusion::msg::Imu> out_;
  fusion::runtime::TimerService::Id timer_ = 0;
  int64_t limit_ = 0, published_ = 0;
};

}  // namespace

// (4) The registration: the type name used in launch files.
FUSION_REGISTER_COMPONENT("example_ticker", Ticker)
