// example_relay: IMU in, the same IMU out on another topic (see README.md).
#include <chrono>
#include <thread>

#include "fusion/runtime/component.hpp"

namespace {

using fusion::runtime::ComponentSpec;
using fusion::runtime::Direction;
using fusion::runtime::ParamSpec;
using fusion::runtime::QosRole;

class Relay : public fusion::runtime::Component {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "republishes IMU samples on another topic (runtime example)";
    s.params = {
        ParamSpec::String("frame_id", "").doc("rewrite the header's frame id; empty keeps it"),
        ParamSpec::Double("stop_delay_s", 0)
            .range(0, 3600)
            .withUnit("s")
            .doc("stop() sleeps this long: a component slow to stop (tests of the runtime's stop "
                 "watchdog)")};
    const char* imu = fusion::runtime::WireTraits<fusion::msg::Imu>::name;
    s.topics = {
        {"in", Direction::kSubscribe, imu, "imu", QosRole::kSensor, "samples to relay"},
        {"out", Direction::kPublish, imu, "imu_relayed", QosRole::kSensor, "relayed samples"}};
    return s;
  }

  void configure() override {
    frame_ = params().getString("frame_id");
    stop_delay_s_ = params().getDouble("stop_delay_s");
    out_ = advertise<fusion::msg::Imu>("out");
    subscribe<fusion::msg::Imu>("in", [this](const fusion::msg::Imu& m) { relay(m); });
  }

  void stop() override {
    if (stop_delay_s_ > 0)
      std::this_thread::sleep_for(std::chrono::duration<double>(stop_delay_s_));
  }

 private:
  void relay(const fusion::msg::Imu& in) {
    if (in.header().stamp_ns() < last_stamp_) ++counter("stale_or_reordered");
    last_stamp_ = in.header().stamp_ns();
    copy_ = in;
    if (!frame_.empty()) copy_.header().frame_id(frame_);
    out_.publish(copy_);
    ++counter("relayed");
  }

  std::string frame_;
  double stop_delay_s_ = 0;
  fusion::msg::Imu copy_;
  fusion::runtime::Publisher<fusion::msg::Imu> out_;
  int64_t last_stamp_ = std::numeric_limits<int64_t>::min();
};

}  // namespace

FUSION_REGISTER_COMPONENT("example_relay", Relay)
