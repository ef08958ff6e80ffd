// example_relay: IMU in, the same IMU out on another topic (see README.md).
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
        ParamSpec::String("frame_id", "").doc("rewrite the header's frame id; empty keeps it")};
    const char* imu = fusion::runtime::WireTraits<fusion::msg::Imu>::name;
    s.topics = {
        {"in", Direction::kSubscribe, imu, "imu", QosRole::kSensor, "samples to relay"},
        {"out", Direction::kPublish, imu, "imu_relayed", QosRole::kSensor, "relayed samples"}};
    return s;
  }

  void configure() override {
    frame_ = params().getString("frame_id");
    out_ = advertise<fusion::msg::Imu>("out");
    subscribe<fusion::msg::Imu>("in", [this](const fusion::msg::Imu& m) { relay(m); });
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
  fusion::msg::Imu copy_;
  fusion::runtime::Publisher<fusion::msg::Imu> out_;
  int64_t last_stamp_ = std::numeric_limits<int64_t>::min();
};

}  // namespace

FUSION_REGISTER_COMPONENT("example_relay", Relay)
