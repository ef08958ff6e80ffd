#pragma once
// Delivery settings of a topic. Each QoS role has a default; a launch file may override any
// field per topic (qos: {<topic>: {reliability: best_effort, history_depth: 5, ...}}).
//
// | role     | reliability | durability      | history | use                          |
// |----------|-------------|-----------------|---------|------------------------------|
// | sensor   | reliable    | volatile        | 100     | IMU, GNSS, magnetometer, raw |
// | estimate | reliable    | volatile        | 10      | NavState, Heading            |
// | command  | reliable    | transient local | 10      | resets, mode changes         |
// | health   | reliable    | transient local | 1       | heartbeats, filter health    |
// Deadline and liveliness lease are off (0) unless set; when set, a reader that misses the
// deadline or loses the writer's liveliness reports it to its component.

#include <cstdint>

#include "fusion/runtime/schema.hpp"

namespace fusion::runtime {

struct QosSettings {
  bool reliable = true;
  bool transient_local = false;
  int history_depth = 10;
  int64_t deadline_ns = 0;          // 0: no deadline
  int64_t liveliness_lease_ns = 0;  // 0: infinite (automatic liveliness)
  bool operator==(const QosSettings& o) const {
    return reliable == o.reliable && transient_local == o.transient_local &&
           history_depth == o.history_depth && deadline_ns == o.deadline_ns &&
           liveliness_lease_ns == o.liveliness_lease_ns;
  }
};

QosSettings defaultQos(QosRole role);

}  // namespace fusion::runtime
