// The synchronizer's description: its parameters and topics (synchronizer.cpp is the component).
#include "synchronizer_spec.hpp"

#include "fusion/runtime/component.hpp"

namespace fusion::components::synchronizer {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

ComponentSpec describe() {
  ComponentSpec s;
  s.summary = "merges sensor streams by sample time (watermarks), aligns, offsets, rejects";
  s.params = {
      ParamSpec::String("streams", "imu,mag,gnss")
          .doc("comma-separated inputs to merge (of imu, mag, gnss, gnss_raw)"),
      ParamSpec::Double("reorder_window_ms", 0)
          .range(0, 60000)
          .withUnit("ms")
          .doc("how far a source's sample may come behind its own newest one (else: backwards)"),
      ParamSpec::Double("max_wait_ms", 1000)
          .range(1, 3.6e6)
          .withUnit("ms")
          .doc("latency bound: a source unheard this long (arrival time) is not waited for; its "
               "older samples are then late. A lossless source: only while no writer of it "
               "has appeared"),
      ParamSpec::String("lossless", "auto")
          .oneOf({"auto", "on", "off"})
          .doc("on: every source is waited for while its writer is alive, whatever the arrival "
               "time (replay: the output is then independent of the load); auto: the sources "
               "published only by drivers at speed 0 in the launch file; off: none (real "
               "time: max_wait_ms bounds the latency)"),
      ParamSpec::Double("silent_holdback_ms", 200)
          .range(0, 60000)
          .withUnit("ms")
          .doc("while a source is silent, the others lag their newest sample by this much, so "
               "the silent one's first sample back (latency) is merged, not late"),
      ParamSpec::Double("jump_intervals", 2.5)
          .range(1.5, 1e6)
          .doc("a sample more than this many of its stream's typical intervals ahead of the "
               "stream's time is a jump: held until the other streams reach it, refused if its "
               "stream goes on from where it was"),
      ParamSpec::Double("jump_confirm_s", 1)
          .range(0, 3600)
          .withUnit("s")
          .doc("a stream with no other stream to corroborate it takes a jump once this much "
               "sample time of consistent samples follows it"),
      ParamSpec::Double("max_future_s", 60)
          .range(1e-3, 1e9)
          .withUnit("s")
          .doc("a stream's first sample this far ahead of the other streams is held until they "
               "come this near; a stream with no other beside it refuses a jump this long"),
      ParamSpec::Double("max_rate_radps", 100)
          .range(1e-3, 1e9)
          .withUnit("rad/s")
          .doc("an IMU sample with an angular rate beyond this on any axis is rejected "
               "(out_of_range; 100 rad/s is 5700 deg/s, above any MEMS full scale: set your "
               "gyro's)"),
      ParamSpec::Double("max_specific_force_mps2", 2000)
          .range(1e-3, 1e9)
          .withUnit("m/s^2")
          .doc("an IMU sample with a specific force beyond this on any axis is rejected "
               "(out_of_range; 2000 m/s^2 is 200 g)"),
      ParamSpec::Double("max_field_uT", 10000)
          .range(1e-3, 1e9)
          .withUnit("uT")
          .doc("a magnetometer sample beyond this on any axis is rejected (out_of_range)"),
      ParamSpec::Double("max_altitude_m", 1e5)
          .range(1, 1e9)
          .withUnit("m")
          .doc("a GNSS fix with a height beyond +-this is rejected (out_of_range)"),
      ParamSpec::Double("max_speed_mps", 2000)
          .range(1e-3, 1e9)
          .withUnit("m/s")
          .doc("a GNSS fix faster than this is rejected (out_of_range)"),
      ParamSpec::Double("max_abs_temperature_c", 200)
          .range(1, 1e6)
          .withUnit("degC")
          .doc("an IMU sample with a temperature beyond +-this is rejected (out_of_range; NaN: "
               "not measured)"),
      ParamSpec::Int("max_satellites", 128)
          .range(1, 100000)
          .doc("a raw GNSS epoch with more satellites is rejected (out_of_range)"),
      ParamSpec::Double("imu_clock_offset_s", 0)
          .withUnit("s")
          .doc("added to the imu's sample times"),
      ParamSpec::Double("mag_clock_offset_s", 0)
          .withUnit("s")
          .doc("added to the mag's sample times"),
      ParamSpec::Double("gnss_clock_offset_s", 0)
          .withUnit("s")
          .doc("added to the gnss's sample times"),
      ParamSpec::Double("gnss_raw_clock_offset_s", 0)
          .withUnit("s")
          .doc("added to the gnss_raw's sample times"),
      ParamSpec::String("reference", "")
          .oneOf({"", "imu", "mag", "gnss"})
          .doc("stream the aligned streams are interpolated to (\"\": none)"),
      ParamSpec::String("align", "")
          .doc("comma-separated streams interpolated to the reference's times (linear)"),
      ParamSpec::Double("max_gap_ms", 200)
          .range(0, 1e6)
          .withUnit("ms")
          .doc("no interpolation across a longer gap"),
      ParamSpec::Int("batch_max", 128)
          .range(1, 4096)
          .doc("most samples in one output message: the samples one release of the merger "
               "gives (the sources' data up to the slowest one's newest sample), and those of "
               "the inputs queued behind it (a burst), go out in one message, or in several of "
               "this size. 1: a message per sample (each costs a reader a wake-up, or a task)"),
      ParamSpec::String("flow_control", "auto")
          .oneOf({"auto", "true", "false"})
          .doc("output back-pressure: wait for the consumers' acknowledgments every 500 "
               "messages, or every half the output topic's history depth if that is fewer "
               "(replay as fast as possible, lossless, without overrunning a slow "
               "consumer in any process); auto: when a source is lossless (a data-paced "
               "replay, see `lossless`)"),
  };
  s.topics = {
      {"imu", Direction::kSubscribe, runtime::WireTraits<msg::Imu>::name, "imu", QosRole::kSensor,
       "IMU input"},
      {"mag", Direction::kSubscribe, runtime::WireTraits<msg::MagneticField>::name, "mag",
       QosRole::kSensor, "magnetometer input"},
      {"gnss", Direction::kSubscribe, runtime::WireTraits<msg::GnssFix>::name, "gnss",
       QosRole::kSensor, "GNSS input"},
      {"gnss_raw", Direction::kSubscribe, runtime::WireTraits<msg::GnssRaw>::name, "gnss_raw",
       QosRole::kSensor, "raw GNSS measurements (tightly coupled filters)"},
      {"out", Direction::kPublish, runtime::WireTraits<msg::SyncedBatch>::name, "sync",
       QosRole::kSensor, "the merged, ordered stream, in the batches it is released in"},
  };
  return s;
}

}  // namespace fusion::components::synchronizer
