// Forged stamps cannot steer a stream (core/time/stream_time.hpp): while the federated vehicle
// drives at 2x real time, a second participant impersonating the drivers publishes into the IMU,
// magnetometer and GNSS topics, each: one sample stamped 10^6 s ahead, two agreeing ones 10^6 s
// ahead 0.1 s apart, and for 5 s of data a sample at every real one whose stamps climb 0.5 s per
// sample (far faster than the stream). Every consumer that keeps the stream's time — the
// synchronizer, nav_now (which reads the raw IMU and once propagated a 10^6 s gap in 10^8 steps),
// the recorder — refuses each forged sample and counts it; no real sample is refused as
// "backwards" or "late"; the estimates are byte for byte those of the run without the forgeries.
// The raw GNSS epochs of the tightly coupled vehicle, the same.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <thread>

#include "dds_probe.hpp"
#include "process.hpp"
#include "read_file.hpp"
#include "run_summary.hpp"
#include "test_domain.hpp"

using namespace std::chrono_literals;
using fusion::test::Process;
namespace fsys = std::filesystem;
namespace msg = fusion::msg;

namespace {

const std::string kFusion = FUSION_CLI;
constexpr int64_t kFar = 1'000'000'000'000'000;  // 10^6 s

long count(const std::map<std::string, long>& c, const std::string& k) {
  const auto it = c.find(k);
  return it == c.end() ? 0 : it->second;
}

long rows(const std::string& file) {
  const std::string s = fusion::test::readFile(file);
  return static_cast<long>(std::count(s.begin(), s.end(), '\n')) - 1;
}

// One stream under attack: the vehicle's own samples seen by the probe (the newest, to copy and
// forge around) and the forged ones written into the same topic.
template <class T>
class Forger {
 public:
  // climb_ns: how far each forged sample of the climb is ahead of the one before (five of the
  // stream's intervals: faster than the stream by five).
  Forger(fusion::runtime::Participant& p, const std::string& topic, std::string driver,
         int64_t climb_ns)
      : driver_(std::move(driver)), climb_ns_(climb_ns), out_(p, topic, deep()) {
    in_ = p.createReader(topic, fusion::runtime::WireTraits<T>::name, {},
                         [this](fusion::runtime::SampleHandle h) {
                           const auto& s = *static_cast<const T*>(h.get());
                           if (s.header().frame_id() == "forged") return;
                           std::lock_guard<std::mutex> lock(m_);
                           last_ = s;
                           newest_ = s.header().stamp_ns();
                           ++real_;
                         });
  }
  static fusion::runtime::QosSettings deep() {
    fusion::runtime::QosSettings q;
    q.history_depth = 5000;
    return q;
  }
  bool ready(int readers) { return out_.waitMatched(readers, 30s); }
  int64_t newest() const { return newest_.load(); }
  long real() const { return real_.load(); }
  // A copy of the vehicle's newest sample at stamp t.
  void forge(int64_t t) {
    T s;
    {
      std::lock_guard<std::mutex> lock(m_);
      s = last_;
    }
    s.header().stamp_ns(t);
    s.header().source(driver_);
    s.header().frame_id("forged");  // for the probe's own reader, which sees these too
    s.header().seq(static_cast<uint64_t>(1'000'000 + sent_));
    if (out_.write(s)) ++sent_;
    out_.waitAcknowledged(10s);
  }
  long sent() const { return sent_; }

  // The attack, on the stream's own data time: at +5 s of data one far-future sample, at +10 s
  // two that agree, from +15 s for 5 s one at every real sample, climbing climb_ns a sample.
  void attack(const std::atomic<bool>& stop) {
    const int64_t t0 = newest();
    auto waitData = [&](int64_t t) {
      while (!stop && newest() < t)
        std::this_thread::sleep_for(1ms);
    };
    waitData(t0 + 5'000'000'000);
    forge(newest() + kFar);
    waitData(t0 + 10'000'000'000);
    forge(newest() + kFar);
    forge(newest() + kFar + 100'000'000);
    waitData(t0 + 15'000'000'000);
    const int64_t base = newest();
    long seen = real();
    for (int k = 1; !stop && newest() < base + 5'000'000'000; ++k) {
      while (!stop && real() == seen)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      seen = real();
      forge(base + k * climb_ns_);
    }
  }

 private:
  std::string driver_;
  int64_t climb_ns_;
  fusion::test::Injector<T> out_;
  std::unique_ptr<fusion::runtime::TopicReader> in_;
  std::mutex m_;
  T last_;
  std::atomic<int64_t> newest_{0};
  std::atomic<long> real_{0};
  long sent_ = 0;
};

std::vector<std::string> vehicle(const std::string& file, const std::string& out,
                                 std::vector<std::string> sets = {}) {
  std::vector<std::string> a = {
      kFusion,      "launch", std::string(FUSION_TEST_LAUNCH_DIR) + "/" + file,
      "--duration", "150",    "--idle",
      "3",          "--set",  "components.recorder.parameters.output_dir=" + out};
  for (auto& s : sets) {
    a.push_back("--set");
    a.push_back(std::move(s));
  }
  return a;
}

}  // namespace

TEST(StreamTime, ForgedStampsOnEverySensorStreamSteerNothingAndAreEachCounted) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-stream-time-" + std::to_string(getpid());
  fsys::remove_all(root);
  {
    Process reference(vehicle("federated_now.yaml", root + "/reference"), root + "-ref.log");
    const auto st = reference.wait(150s);
    ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << reference.log();
  }
  Process launch(vehicle("federated_now.yaml", root), root + ".log");
  auto& p = fusion::test::probe();
  Forger<msg::Imu> imu(p, "fed/imu", "imu", 50'000'000);             // 100 Hz
  Forger<msg::MagneticField> mag(p, "fed/mag", "mag", 100'000'000);  // 50 Hz
  Forger<msg::GnssFix> gnss(p, "fed/gnss", "gnss", 500'000'000);     // 10 Hz: +0.5 s a fix
  // The synchronizer, the recorder, the probe's own reader (and nav_now for the IMU).
  ASSERT_TRUE(imu.ready(4) && mag.ready(3) && gnss.ready(3)) << launch.log();
  ASSERT_TRUE(fusion::runtime::waitFor(
      [&] { return imu.newest() > 0 && mag.newest() > 0 && gnss.newest() > 0; }, 30s))
      << launch.log();
  std::atomic<bool> stop{false};
  std::thread a([&] { imu.attack(stop); });
  std::thread b([&] { mag.attack(stop); });
  std::thread c([&] { gnss.attack(stop); });
  const auto st = launch.wait(150s);
  stop = true;
  a.join();
  b.join();
  c.join();
  ASSERT_TRUE(st) << "the vehicle did not end";
  const std::string log = launch.log();
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  ASSERT_GT(imu.sent(), 100);  // 3 + one per real sample for 5 s of data (as fast as it goes)
  ASSERT_GT(mag.sent(), 50);
  ASSERT_GT(gnss.sent(), 20);
  std::printf("forged: imu %ld, mag %ld, gnss %ld\n", imu.sent(), mag.sent(), gnss.sent());

  // The synchronizer: each forged sample refused as far future, no real one refused.
  const auto sync = fusion::test::runSummary(log, "sync");
  for (const auto& [s, n] : {std::pair<std::string, long>{"imu", imu.sent()},
                             {"mag", mag.sent()},
                             {"gnss", gnss.sent()}}) {
    EXPECT_EQ(count(sync, s + "_far_future"), n) << s << "\n" << log;
    EXPECT_EQ(count(sync, s + "_backwards"), 0) << s;
    EXPECT_EQ(count(sync, s + "_late"), 0) << s;
  }
  // nav_now refused each forged IMU sample, and the recorder each forged sample of any stream.
  EXPECT_EQ(count(fusion::test::runSummary(log, "now"), "imu_rejected_time_jump"), imu.sent())
      << log;
  EXPECT_EQ(count(fusion::test::runSummary(log, "recorder"), "rejected_time_jump"),
            imu.sent() + mag.sent() + gnss.sent())
      << log;
  EXPECT_EQ(count(fusion::test::runSummary(log, "recorder"), "dropped_out_of_order"), 0) << log;
  // Every real sample recorded; the estimates are the reference's, byte for byte.
  for (const char* f : {"imu", "mag", "gnss"})
    EXPECT_EQ(rows(root + "/fed/" + f + ".csv"), rows(root + "/reference/fed/" + f + ".csv")) << f;
  for (const char* est : {"master", "local_gnss", "local_mag"}) {
    const std::string file = std::string("/fed/nav_") + est + ".csv";
    EXPECT_EQ(fusion::test::readFile(root + file),
              fusion::test::readFile(root + "/reference" + file))
        << est << " estimates differ from the run without the forged stamps";
  }
  // nav_now went on to the end of the data (it applies the fused estimates when they arrive, at
  // real time: its rows need not be the reference's bytes).
  const long now_rows = rows(root + "/fed/nav_now.csv");
  const long now_ref = rows(root + "/reference/fed/nav_now.csv");
  EXPECT_GT(now_rows, now_ref * 98 / 100) << "nav_now stopped early";
  if (!HasFailure()) fsys::remove_all(root);
}

// The raw GNSS epochs of the tightly coupled vehicle (tests/launch/tight_coupling.yaml, 160 s of
// data at 8x real time), attacked the same way.
TEST(StreamTime, ForgedRawGnssStampsSteerNothingAndAreEachCounted) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-stream-time-raw-" + std::to_string(getpid());
  fsys::remove_all(root);
  auto run = [&](const std::string& out) {
    return vehicle(
        "tight_coupling.yaml", out,
        {"components.recorder.parameters.record=tight/nav,loose/nav",
         "components.recorder.parameters.run_name=tc", "components.imu.parameters.speed=8",
         "components.gnss.parameters.speed=8", "qos.gnss_raw.history_depth=5000"});
  };
  {
    Process reference(run(root + "/reference"), root + "-ref.log");
    const auto st = reference.wait(150s);
    ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << reference.log();
  }
  Process launch(run(root), root + ".log");
  auto& p = fusion::test::probe();
  Forger<msg::GnssRaw> raw(p, "tc/gnss_raw", "gnss", 5'000'000'000);  // 1 Hz
  ASSERT_TRUE(raw.ready(2)) << launch.log();
  ASSERT_TRUE(fusion::runtime::waitFor([&] { return raw.newest() > 0; }, 30s)) << launch.log();
  std::atomic<bool> stop{false};
  std::thread a([&] { raw.attack(stop); });
  const auto st = launch.wait(150s);
  stop = true;
  a.join();
  ASSERT_TRUE(st) << "the vehicle did not end";
  const std::string log = launch.log();
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  ASSERT_GT(raw.sent(), 3);
  const auto sync = fusion::test::runSummary(log, "sync");
  EXPECT_EQ(count(sync, "gnss_raw_far_future"), raw.sent()) << log;
  EXPECT_EQ(count(sync, "gnss_raw_backwards"), 0);
  EXPECT_EQ(count(sync, "gnss_raw_late"), 0);
  for (const char* est : {"tight", "loose"}) {
    const std::string file = std::string("/tc/nav_") + est + ".csv";
    EXPECT_EQ(fusion::test::readFile(root + file),
              fusion::test::readFile(root + "/reference" + file))
        << est << " estimates differ from the run without the forged stamps";
  }
  if (!HasFailure()) fsys::remove_all(root);
}
