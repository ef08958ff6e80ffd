// The synchronizer in a Node against fake topics: what one release of its merger gives goes out as
// one SyncedBatch (or several of at most batch_max samples), and the samples a consumer takes out
// of the batches are those, in that order, of a message per sample. The input is a 1 kHz IMU with
// stamps off any grid (0.37 ms + up to +-0.2 ms of jitter) and a 10 Hz GNSS 3.1 ms off the IMU,
// each fix sent 30 ms after its stamp (behind the IMU samples that follow it), as a receiver's
// latency makes it.
#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "dds_probe.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"
#include "test_domain.hpp"

using namespace fusion::runtime;

namespace {

constexpr int64_t kMs = 1'000'000;

std::string launch(int batch_max) {
  return "vehicle: car\n"
         "qos:\n"
         "  imu: {history_depth: 5000}\n"
         "  gnss: {history_depth: 5000}\n"
         "  sync: {history_depth: 5000}\n"
         "components:\n"
         "  s: {type: synchronizer, queue_limit: 0, parameters: {streams: \"imu,gnss\", "
         "lossless: on, "
         "batch_max: " +
         std::to_string(batch_max) +
         "}}\n"
         "nodes:\n"
         "  n: {components: [s]}\n";
}

fusion::msg::Imu imu(int64_t t, uint64_t seq) {
  fusion::msg::Imu m;
  m.header().stamp_ns(t);
  m.header().seq(seq);
  m.header().source("imu0");
  m.specific_force_mps2().z(-9.81);
  m.temperature_c(20);
  return m;
}

fusion::msg::GnssFix fix(int64_t t, uint64_t seq) {
  fusion::msg::GnssFix m;
  m.header().stamp_ns(t);
  m.header().seq(seq);
  m.header().source("gnss0");
  m.lat_deg(47.4);
  m.lon_deg(8.5);
  m.alt_m(500);
  m.fix_type(3);
  m.num_sats(9);
  std::array<double, 9> c{};
  c[0] = c[4] = c[8] = 1.0;
  m.position_covariance_ned(c);
  m.velocity_covariance_ned(c);
  return m;
}

struct Out {
  std::vector<fusion::msg::SyncedBatch> batches;
  std::vector<fusion::msg::SyncedSample> samples;  // the batches' samples, in order
};

// 2 s of data through a synchronizer with this batch_max; the output once it stops growing.
Out run(int batch_max) {
  Node node(loadLaunchString(launch(batch_max), "s.yaml"), "n");
  node.start();
  // Histories deeper than the input (as the launch file's qos): nothing is replaced unread,
  // whatever the machine's load.
  QosSettings deep = defaultQos(QosRole::kSensor);
  deep.history_depth = 5000;
  fusion::test::Injector<fusion::msg::Imu> in_imu{fusion::test::probe(), "car/imu", deep};
  fusion::test::Injector<fusion::msg::GnssFix> in_gnss{fusion::test::probe(), "car/gnss", deep};
  fusion::test::Collector<fusion::msg::SyncedBatch> out{fusion::test::probe(), "car/sync", deep};
  EXPECT_TRUE(in_imu.waitMatched() && in_gnss.waitMatched());
  EXPECT_TRUE(waitFor([&] { return out.matched() > 0 && node.matched("s", "out") > 0; },
                      std::chrono::seconds(10)));
  std::mt19937 rng(7);  // the same input in every run
  std::uniform_int_distribution<int64_t> jitter(-200'000, 200'000);
  std::vector<int64_t> fixes;  // stamps of the fixes not sent yet
  uint64_t gnss_seq = 0;
  for (int k = 0; k < 2000; ++k) {
    const int64_t t = 1'000'000'000 + k * kMs + 370'000 + jitter(rng);
    if (k % 100 == 0) fixes.push_back(t + 3'100'000);
    in_imu.write(imu(t, static_cast<uint64_t>(k)));
    // A fix goes out 30 ms after its stamp.
    while (!fixes.empty() && fixes.front() + 30 * kMs <= t) {
      in_gnss.write(fix(fixes.front(), gnss_seq++));
      fixes.erase(fixes.begin());
    }
  }
  for (const int64_t t : fixes)
    in_gnss.write(fix(t, gnss_seq++));
  EXPECT_TRUE(in_imu.waitAcknowledged(std::chrono::seconds(30)));
  EXPECT_TRUE(in_gnss.waitAcknowledged(std::chrono::seconds(30)));
  // The end of both streams (writers gone): the synchronizer releases what it held, so every
  // sample comes out, whatever the machine's load.
  in_imu.close();
  in_gnss.close();
  const std::size_t expected = 2000 + gnss_seq;
  EXPECT_TRUE(waitFor(
      [&] {
        std::size_t m = 0;
        for (const auto& b : out.samples())
          m += b.samples().size();
        return m == expected;
      },
      std::chrono::seconds(30)))
      << "not every sample came out";
  node.stop();
  Out o;
  o.batches = out.samples();
  for (const auto& b : o.batches)
    for (const auto& s : b.samples())
      o.samples.push_back(s);
  return o;
}

}  // namespace

TEST(Synchronizer, SendsWhatOneReleaseGivesInOneMessageAndTheSamplesOfAMessagePerSample) {
  fusion::test::testDomain();
  const Out batched = run(16);
  const Out single = run(1);

  // Every sample: 2 000 IMU samples and 20 fixes.
  ASSERT_EQ(batched.samples.size(), 2020u);
  ASSERT_EQ(batched.samples.size(), single.samples.size());
  for (std::size_t i = 0; i < batched.samples.size(); ++i) {
    const auto& a = batched.samples[i];
    const auto& b = single.samples[i];
    ASSERT_EQ(a.header().stamp_ns(), b.header().stamp_ns()) << "sample " << i;
    ASSERT_EQ(a.stream(), b.stream()) << "sample " << i;
    ASSERT_EQ(a.origin_seq(), b.origin_seq()) << "sample " << i;
    ASSERT_EQ(a.header().seq(), i) << "each sample's seq counts samples";
    ASSERT_EQ(a.header().source(), "s");
    if (i > 0) {
      ASSERT_GE(a.header().stamp_ns(), batched.samples[i - 1].header().stamp_ns());
    }
  }

  // A message per sample with batch_max 1; with 16, the ~100 samples of each release in
  // messages of at most 16, each stamped with its last sample's time and counted by its seq.
  for (const auto& b : single.batches)
    EXPECT_EQ(b.samples().size(), 1u);
  std::size_t full = 0;
  for (std::size_t i = 0; i < batched.batches.size(); ++i) {
    const auto& b = batched.batches[i];
    ASSERT_FALSE(b.samples().empty());
    EXPECT_LE(b.samples().size(), 16u);
    EXPECT_EQ(b.header().seq(), i);
    EXPECT_EQ(b.header().stamp_ns(), b.samples().back().header().stamp_ns());
    full += b.samples().size() == 16 ? 1 : 0;
  }
  EXPECT_LE(batched.batches.size(), batched.samples.size() / 8)
      << "the IMU samples that waited for a fix go out together, not one by one";
  EXPECT_GE(full, 100u);
}
