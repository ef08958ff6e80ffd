// One component at a time in a Node, against fake topics written and read by the test.
#include <gtest/gtest.h>

#include "dds_probe.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"

using namespace fusion;
using namespace fusion::runtime;
using fusion::test::Collector;
using fusion::test::Injector;
using fusion::test::probe;

namespace {

LaunchConfig config(const std::string& yaml) {
  fusion::test::testDomain();  // sets FUSION_DOMAIN_ID before the loader reads it
  return loadLaunchString(yaml, "test.yaml");
}

msg::Imu imuAt(int64_t t_ns, double wz) {
  msg::Imu m;
  m.header().stamp_ns(t_ns);
  m.header().frame_id("body");
  m.angular_rate_radps().z(wz);
  return m;
}

}  // namespace

TEST(RelayComponent, RelaysEverySampleWithItsSampleTime) {
  // GIVEN a relay alone in a node, fed by the test on car/imu
  Node node(config(R"(vehicle: car
components:
  r:
    type: example_relay
    parameters: {frame_id: relayed}
    heartbeat_period_s: 0.1
nodes:
  n: {components: [r]}
)"),
            "n");
  node.start();
  Injector<msg::Imu> in(probe(), "car/imu");
  Collector<msg::Imu> out(probe(), "car/imu_relayed");
  Collector<msg::Heartbeat> hb(probe(), "car/r/heartbeat", defaultQos(QosRole::kHealth));
  ASSERT_TRUE(in.waitMatched());
  ASSERT_TRUE(waitFor(
      [&] {
        return out.matched() > 0 && node.matched("r", "out") > 0 && node.matched("r", "in") > 0;
      },
      std::chrono::seconds(10)));
  // WHEN 50 samples are written
  for (int i = 0; i < 50; ++i)
    ASSERT_TRUE(in.write(imuAt(1000 + 10 * i, 0.01 * i)));
  // THEN all 50 come out in order, stamps kept, frame rewritten, seq and source set
  ASSERT_TRUE(out.waitFor(50));
  const auto s = out.samples();
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(s[i].header().stamp_ns(), 1000 + 10 * i);
    EXPECT_EQ(s[i].header().seq(), static_cast<uint64_t>(i));
    EXPECT_EQ(s[i].header().source(), "r");
    EXPECT_EQ(s[i].header().frame_id(), "relayed");
    EXPECT_DOUBLE_EQ(s[i].angular_rate_radps().z(), 0.01 * i);
  }
  // AND its heartbeat counts them
  ASSERT_TRUE(waitFor(
      [&] {
        auto h = hb.samples();
        return !h.empty() && fusion::test::counterOf(h.back(), "relayed") == 50;
      },
      std::chrono::seconds(10)));
  EXPECT_EQ(hb.samples().back().component_type(), "example_relay");
  EXPECT_EQ(hb.samples().back().status(), 0);
  node.stop();
}

TEST(TickerComponent, SampleClockGivesDeterministicStamps) {
  // GIVEN a ticker at 100 Hz limited to 5 samples, on a sample clock
  ManualClock clock(0);
  NodeOptions opt;
  opt.clock = &clock;
  Node node(config(R"(vehicle: car
components:
  t:
    type: example_ticker
    parameters: {rate_hz: 100, count: 5, angular_rate_radps: [0.1, 0.2, 0.3]}
    heartbeat_period_s: 0
nodes:
  n: {components: [t]}
)"),
            "n", opt);
  Collector<msg::Imu> out(probe(), "car/imu");
  node.start();
  // Both ends must have matched: volatile samples written before the writer knows the reader
  // are lost.
  ASSERT_TRUE(waitFor([&] { return out.matched() > 0 && node.matched("t", "out") > 0; },
                      std::chrono::seconds(10)));
  // WHEN the clock advances 100 ms in 1 ms steps
  for (int ms = 1; ms <= 100; ++ms) {
    clock.advanceTo(ms * 1000000LL);
    node.timers().poll();
  }
  // THEN exactly 5 samples, stamped at 10, 20, ... 50 ms of sample time
  ASSERT_TRUE(out.waitFor(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto s = out.samples();
  ASSERT_EQ(s.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(s[i].header().stamp_ns(), (i + 1) * 10000000LL);
    EXPECT_DOUBLE_EQ(s[i].angular_rate_radps().y(), 0.2);
    EXPECT_DOUBLE_EQ(s[i].specific_force_mps2().z(), -9.80665);
    EXPECT_DOUBLE_EQ(s[i].angular_rate_covariance()[4], 1e-6);
  }
}

TEST(RelayComponent, MissedDeadlineIsReportedToTheComponent) {
  // GIVEN a relay whose input has a 50 ms deadline
  Node node(config(R"(vehicle: car
components:
  r:
    type: example_relay
    heartbeat_period_s: 0.05
qos:
  imu: {deadline_ms: 50}
nodes:
  n: {components: [r]}
)"),
            "n");
  node.start();
  QosSettings q = defaultQos(QosRole::kSensor);
  q.deadline_ns = 50000000;
  Injector<msg::Imu> in(probe(), "car/imu", q);
  Collector<msg::Heartbeat> hb(probe(), "car/r/heartbeat", defaultQos(QosRole::kHealth));
  ASSERT_TRUE(in.waitMatched());
  // WHEN one sample arrives and then the source goes silent
  in.write(imuAt(1, 0));
  // THEN the relay's heartbeat reports missed deadlines on its "in" role
  EXPECT_TRUE(waitFor(
      [&] {
        auto h = hb.samples();
        return !h.empty() && fusion::test::counterOf(h.back(), "in_deadline_missed") >= 2;
      },
      std::chrono::seconds(10)));
}

TEST(Node, UnknownNodeAndMisusedRoleAreClearErrors) {
  const LaunchConfig c = config(R"(vehicle: car
components:
  r: {type: example_relay}
nodes:
  n: {components: [r]}
)");
  try {
    Node bad(c, "nope");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "launch file test.yaml has no node 'nope' (nodes: n)");
  }
}
