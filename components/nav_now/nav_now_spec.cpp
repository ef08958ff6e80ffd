// nav_now's description: its parameters and topics (nav_now.cpp is the component).
#include "nav_now_spec.hpp"

#include "../common/imu_noise.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::components::nav_now {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

ComponentSpec describe() {
  ComponentSpec s;
  s.summary =
      "the fused state at IMU rate and latency: the delayed fused estimate carried to "
      "every IMU sample (output predictor)";
  s.params = {
      ParamSpec::Double("buffer_s", 20)
          .range(0.01, 600)
          .withUnit("s")
          .doc("IMU history kept: a fused estimate older than this (behind the newest IMU "
               "sample) cannot be used (counted, warned)"),
      ParamSpec::Double("smoothing_tau_s", 0.2)
          .range(0, 60)
          .withUnit("s")
          .doc("time constant over which a new fused estimate's correction is blended in (0: "
               "the output steps by it at once); the remaining offset is added to the "
               "covariance"),
      ParamSpec::Double("max_span_s", 1)
          .range(1e-3, 3600)
          .withUnit("s")
          .doc("a longer interval between IMU samples is not propagated across: the output "
               "stops there and starts again from the next fused estimate after it "
               "(imu_rejected_span)"),
      ParamSpec::Double("jump_lead_s", 0)
          .range(0, 3600)
          .withUnit("s")
          .doc("an IMU (or fused) stamp that jumps ahead of its stream is used once the other "
               "stream (fused, or IMU) is within this of it (0: has reached it; the fused stream "
               "lags the IMU by the master's delay, so more lets forged IMU stamps within that "
               "delay through); refused if its own stream goes on from where it was "
               "(imu_rejected_time_jump, fused_rejected_time_jump)"),
      ParamSpec::Double("max_gap_ms", 50)
          .range(0.1, 1e6)
          .withUnit("ms")
          .doc("a longer interval between IMU samples is crossed holding the earlier sample "
               "(counted as a gap)"),
      ParamSpec::Double("imu_clock_offset_s", 0)
          .withUnit("s")
          .doc("added to the IMU's sample times; left at 0, the imu_clock_offset_s of the "
               "synchronizer that merges the same IMU topic (so the output is on the fused "
               "estimate's time base)"),
      ParamSpec::Double("replay_latency_s", 0.2)
          .range(0, 60)
          .withUnit("s")
          .doc("in a data-paced replay (every IMU publisher a driver at speed 0), the fused "
               "estimate stamped T is applied at IMU time T + this, so the output does not "
               "depend on how far the replay's threads run ahead; in real time it is applied "
               "when it arrives"),
      ParamSpec::Double("no_fused_warning_s", 60)
          .range(0.1, 1e6)
          .withUnit("s")
          .doc("IMU data time without any fused estimate after which it is a problem (warned "
               "while it lasts; still so at the end: exit 3)"),
  };
  for (auto& n : imuNoiseParams(" (default: the fused filter's)"))
    s.params.push_back(std::move(n));
  s.topics = {
      {"imu", Direction::kSubscribe, runtime::WireTraits<msg::Imu>::name, "imu", QosRole::kSensor,
       "IMU samples, straight from the driver"},
      {"fused", Direction::kSubscribe, runtime::WireTraits<msg::NavState>::name, "master/nav",
       QosRole::kEstimate,
       "the fused (delayed) estimate: the integration filter's or a "
       "filter's"},
      {"nav", Direction::kPublish, runtime::WireTraits<msg::NavState>::name, "{instance}/nav",
       QosRole::kSensor, "the current state, one per IMU sample"},
  };
  return s;
}

// The ins_filter whose noise model the fused covariance has: the publisher of `fused` if it is
// an ins_filter, or the first local of the integration_filter that publishes it.
const runtime::Params* fusedFilterParams(const runtime::LaunchConfig& cfg, const std::string& self,
                                         std::string* filter_name) {
  const auto* in = cfg.components.at(self).topic("fused");
  if (!in) return nullptr;
  for (const auto& [inst, cc] : cfg.components)
    for (const auto& b : cc.topics) {
      if (b.direction != Direction::kPublish || b.topic != in->topic) continue;
      if (cc.type == "ins_filter") {
        *filter_name = inst;
        return &cc.params;
      }
      if (cc.type == "integration_filter") {
        const auto locals = runtime::splitList(cc.params.getString("locals"));
        const auto it = locals.empty() ? cfg.components.end() : cfg.components.find(locals[0]);
        if (it != cfg.components.end() && it->second.type == "ins_filter") {
          *filter_name = it->first;
          return &it->second.params;
        }
      }
    }
  return nullptr;
}

double imuClockOffset(const runtime::LaunchConfig& cfg, const std::string& inst) {
  const auto& self = cfg.components.at(inst);
  if (!(self.param_is_default.count("imu_clock_offset_s") &&
        self.param_is_default.at("imu_clock_offset_s")))
    return self.params.getDouble("imu_clock_offset_s");
  const auto* in = self.topic("imu");
  for (const auto& [other, cc] : cfg.components) {
    if (cc.type != "synchronizer") continue;
    const auto* b = cc.topic("imu");
    if (b && in && b->topic == in->topic) return cc.params.getDouble("imu_clock_offset_s");
  }
  return 0;
}

}  // namespace fusion::components::nav_now
