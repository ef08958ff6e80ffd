// Hostile input at scale, into a running vehicle: a second participant on the vehicle's domain
// publishes at least 100,000 malformed samples of each sensor type on the vehicle's own sensor
// topics while the vehicle drives — NaN, infinite, huge (finite but beyond the sensor's full
// scale), negative, asymmetric and indefinite covariances, stamps far ahead (descending, so that
// no two agree on a forward jump) and far behind, and copies of the vehicle's own samples. The
// vehicle must not crash, must publish no non-finite estimate, must stay as accurate and
// consistent as without the flood, and must count every refused sample by reason in its
// end-of-run summary.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "dds_probe.hpp"
#include "evaluate_table.hpp"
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
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long kPerType = 102'000;  // malformed samples of each sensor type

// The kinds of malformed sample, in the order they are cycled through; each lands in one counter
// of the synchronizer (`<stream>_<counter>`).
// Every kind but kForeign impersonates the vehicle's own driver (its header names it): a
// foreign source is refused before any value is looked at.
enum Kind { kNotFinite, kHuge, kBadCov, kAhead, kBehind, kForeign, kCopy, kKinds };
const char* kCounter[kKinds] = {"rejected_not_finite",
                                "rejected_out_of_range",
                                "rejected_bad_covariance",
                                "far_future",
                                "backwards",
                                "rejected_unknown_source",
                                ""};

std::array<double, 9> diag(double v) {
  return {v, 0, 0, 0, v, 0, 0, 0, v};
}

// Covariance faults, cycled: negative variance, asymmetric, indefinite (correlation 2), 1e300.
std::array<double, 9> badCov(long i) {
  switch (i % 4) {
    case 0:
      return {-1, 0, 0, 0, 1, 0, 0, 0, 1};
    case 1:
      return {1, 0.5, 0, 0, 1, 0, 0, 0, 1};
    case 2:
      return {1, 2, 0, 2, 1, 0, 0, 0, 1};
    default:
      return diag(1e300);
  }
}
double nonFinite(long i) {
  return i % 3 == 0 ? kNaN : i % 3 == 1 ? kInf : -kInf;
}
double huge(long i) {
  return i % 2 ? 1e10 : -1e300;
}
msg::Vector3 v3(double x, double y, double z) {
  msg::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

// The stamp of a malformed sample: near the stream's newest (the value checks refuse it before
// its time matters), far behind it, or far ahead of where it was when the flood began and
// descending (before the stream time of core/time/stream_time.hpp, two that agreed were taken
// for a GNSS back after an outage; now every one is refused: tests/integration/test_stream_time).
int64_t stampFor(Kind k, int64_t newest, int64_t at_start, long i) {
  if (k == kAhead) return at_start + 1'000'000'000'000'000 - i * 1'000'000;  // ~11.6 days ahead
  if (k == kBehind) return newest - 30'000'000'000 - i;
  return newest + 1'000'000;
}

// Every number of every recorded estimate is finite (markers have status 1 and may hold NaN).
long nonFiniteEstimates(const fsys::path& csv, long* rows) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ','))
      header.push_back(c);
  }
  const auto status_col = std::find(header.begin(), header.end(), "status") - header.begin();
  long bad = 0;
  *rows = 0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string c;
    std::vector<std::string> cells;
    while (std::getline(ss, c, ','))
      cells.push_back(c);
    if (static_cast<std::size_t>(status_col) < cells.size() && cells[status_col] != "0") continue;
    ++*rows;
    for (std::size_t i = 1; i < cells.size(); ++i)
      if (!std::isfinite(std::strtod(cells[i].c_str(), nullptr))) {
        ++bad;
        break;
      }
  }
  return bad;
}

struct Flood {
  long sent[kKinds] = {};
  long failed = 0, unacknowledged = 0;
};

// Publishes kPerType malformed samples of T, cycling through the kinds, from the stamps of the
// vehicle's own stream (`newest`); make(kind, i, stamp) builds one, copy() the vehicle's latest.
template <class T, class Make, class Copy>
Flood flood(fusion::test::Injector<T>& out, const std::string& driver,
            const std::atomic<int64_t>& newest, Make make, Copy copy) {
  Flood f;
  const int64_t at_start = newest.load();
  for (long i = 0; i < kPerType; ++i) {
    const Kind k = static_cast<Kind>(i % kKinds);
    T s = k == kCopy ? copy() : make(k, i / kKinds, stampFor(k, newest.load(), at_start, i));
    if (k != kCopy) {
      s.header().source(k == kForeign ? "hostile" : driver);
      s.header().frame_id("forged");  // for the test's own readers, which see these too
    }
    s.header().seq(static_cast<uint64_t>(i));
    if (k == kCopy && s.header().stamp_ns() == 0) continue;  // nothing of the vehicle's yet
    if (!out.write(s)) {
      ++f.failed;
      continue;
    }
    ++f.sent[k];
    // Flow control: the flood goes as fast as the vehicle takes it, and every sample arrives
    // (an unacknowledged sample overwritten in the writer's history would be lost, and the counts
    // could not be checked).
    if (i % 200 == 199 && !out.waitAcknowledged(10s)) ++f.unacknowledged;
  }
  return f;
}

}  // namespace

TEST(HostileSamples, AHundredThousandOfEachSensorTypeAreRefusedByReasonAndChangeNothing) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-hostile-" + std::to_string(getpid());
  fsys::remove_all(root);
  // The federated vehicle in one process at 2x real time (60 s of data, 30 s of wall time): once
  // alone, for the reference, then under the flood.
  auto vehicle = [&](const std::string& out) {
    return std::vector<std::string>{
        kFusion,
        "launch",
        std::string(FUSION_TEST_LAUNCH_DIR) + "/federated_one.yaml",
        "--duration",
        "150",
        "--idle",
        "3",
        "--set",
        "components.recorder.parameters.output_dir=" + out,
        "--set",
        "components.recorder.parameters.record=master/nav,local_gnss/nav,local_mag/nav"};
  };
  {
    Process reference(vehicle(root + "/reference"), root + "-reference.log");
    const auto st = reference.wait(150s);
    ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << reference.log();
  }
  Process launch(vehicle(root), root + ".log");

  auto& p = fusion::test::probe();
  // The vehicle's own latest samples: the stamps to forge around, and the copies to replay.
  std::mutex m;
  msg::Imu last_imu;
  msg::MagneticField last_mag;
  msg::GnssFix last_fix;
  std::atomic<int64_t> imu_t{0}, mag_t{0}, gnss_t{0};
  auto imu_in = p.createReader("fed/imu", fusion::runtime::WireTraits<msg::Imu>::name, {},
                               [&](fusion::runtime::SampleHandle h) {
                                 const auto& s = *static_cast<const msg::Imu*>(h.get());
                                 if (s.header().frame_id() == "forged") return;
                                 std::lock_guard<std::mutex> lock(m);
                                 last_imu = s;
                                 imu_t = s.header().stamp_ns();
                               });
  auto mag_in = p.createReader("fed/mag", fusion::runtime::WireTraits<msg::MagneticField>::name, {},
                               [&](fusion::runtime::SampleHandle h) {
                                 const auto& s = *static_cast<const msg::MagneticField*>(h.get());
                                 if (s.header().frame_id() == "forged") return;
                                 std::lock_guard<std::mutex> lock(m);
                                 last_mag = s;
                                 mag_t = s.header().stamp_ns();
                               });
  auto gnss_in = p.createReader("fed/gnss", fusion::runtime::WireTraits<msg::GnssFix>::name, {},
                                [&](fusion::runtime::SampleHandle h) {
                                  const auto& s = *static_cast<const msg::GnssFix*>(h.get());
                                  if (s.header().frame_id() == "forged") return;
                                  std::lock_guard<std::mutex> lock(m);
                                  last_fix = s;
                                  gnss_t = s.header().stamp_ns();
                                });
  fusion::runtime::QosSettings deep;
  deep.history_depth = 5000;
  fusion::test::Injector<msg::Imu> imu_out(p, "fed/imu", deep);
  fusion::test::Injector<msg::MagneticField> mag_out(p, "fed/mag", deep);
  fusion::test::Injector<msg::GnssFix> gnss_out(p, "fed/gnss", deep);
  // Matched: the synchronizer and the test's own reader.
  ASSERT_TRUE(imu_out.waitMatched(2, 30s) && mag_out.waitMatched(2, 30s) &&
              gnss_out.waitMatched(2, 30s))
      << launch.log();
  // Every stream has a watermark (the vehicle is streaming) before the flood begins.
  ASSERT_TRUE(fusion::runtime::waitFor(
      [&] { return imu_t.load() > 0 && mag_t.load() > 0 && gnss_t.load() > 0; }, 30s))
      << launch.log();

  auto imu = [&](Kind k, long i, int64_t t) {
    msg::Imu s;
    s.header().stamp_ns(t);
    s.angular_rate_radps(v3(0.01, 0, 0));
    s.specific_force_mps2(v3(0, 0, -9.8));
    s.angular_rate_covariance(diag(1e-6));
    s.specific_force_covariance(diag(1e-4));
    s.temperature_c(kNaN);
    if (k == kNotFinite) s.specific_force_mps2(v3(0, nonFinite(i), -9.8));
    if (k == kHuge) s.angular_rate_radps(v3(huge(i), 0, 0));
    if (k == kBadCov) s.angular_rate_covariance(badCov(i));
    return s;
  };
  auto mag = [&](Kind k, long i, int64_t t) {
    msg::MagneticField s;
    s.header().stamp_ns(t);
    s.field_uT(v3(20, 1, 44));
    s.covariance(diag(0.1));
    if (k == kNotFinite) s.field_uT(v3(nonFinite(i), 1, 44));
    if (k == kHuge) s.field_uT(v3(20, huge(i), 44));
    if (k == kBadCov) s.covariance(badCov(i));
    return s;
  };
  auto fix = [&](Kind k, long i, int64_t t) {
    msg::GnssFix s;
    s.header().stamp_ns(t);
    s.lat_deg(47.4);
    s.lon_deg(8.5);
    s.alt_m(500);
    s.velocity_ned_mps(v3(1, 0, 0));
    s.position_covariance_ned(diag(4));
    s.velocity_covariance_ned(diag(0.01));
    s.fix_type(1);
    if (k == kNotFinite) s.alt_m(nonFinite(i));
    if (k == kHuge) {
      if (i % 3 == 0) s.lat_deg(91 + static_cast<double>(i));
      if (i % 3 == 1) s.alt_m(huge(i));
      if (i % 3 == 2) s.velocity_ned_mps(v3(0, 1e5, 0));
    }
    if (k == kBadCov) s.position_covariance_ned(badCov(i));
    return s;
  };
  const auto t0 = std::chrono::steady_clock::now();
  Flood fi, fm, fg;
  std::thread a([&] {
    fi = flood(imu_out, "imu", imu_t, imu, [&] {
      std::lock_guard<std::mutex> lock(m);
      return last_imu;
    });
  });
  std::thread b([&] {
    fm = flood(mag_out, "mag", mag_t, mag, [&] {
      std::lock_guard<std::mutex> lock(m);
      return last_mag;
    });
  });
  std::thread c([&] {
    fg = flood(gnss_out, "gnss", gnss_t, fix, [&] {
      std::lock_guard<std::mutex> lock(m);
      return last_fix;
    });
  });
  a.join();
  b.join();
  c.join();
  const double flood_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int64_t data_at_end = imu_t.load();

  const auto st = launch.wait(150s);
  ASSERT_TRUE(st) << "the vehicle did not end";
  const std::string log = launch.log();
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  for (const Flood* f : {&fi, &fm, &fg}) {
    EXPECT_EQ(f->failed, 0) << "writes refused";
    EXPECT_EQ(f->unacknowledged, 0) << "blocks of 200 not acknowledged within 10 s";
  }
  std::printf(
      "flood: %ld + %ld + %ld samples in %.1f s of wall time (vehicle at t = %.1f s of "
      "data when it ended)\n",
      kPerType, kPerType, kPerType, flood_s, data_at_end * 1e-9);
  ASSERT_LT(data_at_end, 58'000'000'000) << "the flood ended after the vehicle's data: too slow";

  // Every refused sample counted by reason.
  const auto counts = fusion::test::runSummary(log, "sync");
  ASSERT_FALSE(counts.empty()) << log;
  for (const auto& [stream, f] :
       {std::pair<std::string, Flood>{"imu", fi}, {"mag", fm}, {"gnss", fg}}) {
    auto n = [&](const std::string& what) {
      return counts.count(stream + "_" + what) ? counts.at(stream + "_" + what) : 0;
    };
    for (int k : {kNotFinite, kHuge, kBadCov, kAhead, kForeign})
      EXPECT_EQ(n(kCounter[k]), f.sent[k]) << stream << "_" << kCounter[k] << "\n" << log;
    // The samples stamped far behind are backwards; a copy of one of the vehicle's own samples is
    // a duplicate, or late (its original was released already), or backwards (newer ones of the
    // stream arrived before it). The sum is exact: none of the vehicle's own samples was dropped.
    const long dropped = n("backwards") + n("duplicate") + n("late");
    EXPECT_EQ(dropped, f.sent[kBehind] + f.sent[kCopy]) << stream << "\n" << log;
    std::printf("%s: ", stream.c_str());
    for (int k = 0; k < kCopy; ++k)
      std::printf("%s %ld, ", kCounter[k], f.sent[k]);
    std::printf("copies %ld -> backwards, duplicate or late %ld\n", f.sent[kCopy],
                dropped - f.sent[kBehind]);
  }
  // The estimates are the reference's, byte for byte: the flood changed nothing.
  for (const char* est : {"master", "local_gnss", "local_mag"}) {
    const std::string file = std::string("/fed/nav_") + est + ".csv";
    EXPECT_EQ(fusion::test::readFile(root + file),
              fusion::test::readFile(root + "/reference" + file))
        << est << " estimates differ from the run without the flood";
  }
  // No non-finite estimate, every estimator to the end of the data, accurate and consistent.
  for (const char* est : {"master", "local_gnss", "local_mag"}) {
    long rows = 0;
    EXPECT_EQ(nonFiniteEstimates(root + "/fed/nav_" + est + ".csv", &rows), 0) << est;
    EXPECT_GT(rows, 40) << est;
  }
  const auto e = fusion::test::evaluateScores(root + "/fed", 10);
  ASSERT_TRUE(e.count("master") && e.count("local_gnss") && e.count("local_mag"));
  for (const auto& [name, r] : e)
    std::printf("%s: %.3f m, NEES %.2f\n", name.c_str(), r.hor, r.nees);
  EXPECT_LT(e.at("master").hor, 3.0);
  EXPECT_GT(e.at("master").nees, 0.3);
  EXPECT_LT(e.at("master").nees, 12.0);
  for (const char* est : {"local_gnss", "local_mag"}) {
    EXPECT_LT(e.at(est).hor, 5.0) << est;
    EXPECT_LT(e.at(est).nees, 9.0) << est;
  }
  if (!HasFailure()) fsys::remove_all(root);
}

// The raw GNSS epochs of a tightly coupled filter, flooded the same way: a satellite with an
// infinite pseudorange, one 1e12 m away or an epoch of more than 128 satellites, a negative
// pseudorange variance, stamps far ahead and behind, a foreign source, copies of the receiver's own
// epochs.
TEST(HostileSamples, AHundredThousandRawGnssEpochsAreRefusedByReasonAndChangeNothing) {
  fusion::test::testDomain();
  const std::string root = "/tmp/fusion-hostile-raw-" + std::to_string(getpid());
  fsys::remove_all(root);
  // tests/launch/tight_coupling.yaml (160 s of data) at 8x real time: 20 s of wall time.
  auto vehicle = [&](const std::string& out) {
    return std::vector<std::string>{kFusion,
                                    "launch",
                                    std::string(FUSION_TEST_LAUNCH_DIR) + "/tight_coupling.yaml",
                                    "--duration",
                                    "150",
                                    "--idle",
                                    "3",
                                    "--set",
                                    "components.recorder.parameters.output_dir=" + out,
                                    "--set",
                                    "components.recorder.parameters.record=tight/nav,loose/nav",
                                    "--set",
                                    "components.imu.parameters.speed=8",
                                    "--set",
                                    "components.gnss.parameters.speed=8",
                                    "--set",
                                    "qos.gnss_raw.history_depth=5000"};
  };
  {
    Process reference(vehicle(root + "/reference"), root + "-reference.log");
    const auto st = reference.wait(150s);
    ASSERT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << reference.log();
  }
  Process launch(vehicle(root), root + ".log");
  auto& p = fusion::test::probe();
  std::mutex m;
  msg::GnssRaw last;
  std::atomic<int64_t> raw_t{0};
  auto raw_in = p.createReader("tc/gnss_raw", fusion::runtime::WireTraits<msg::GnssRaw>::name, {},
                               [&](fusion::runtime::SampleHandle h) {
                                 const auto& s = *static_cast<const msg::GnssRaw*>(h.get());
                                 if (s.header().frame_id() == "forged") return;
                                 std::lock_guard<std::mutex> lock(m);
                                 last = s;
                                 raw_t = s.header().stamp_ns();
                               });
  fusion::runtime::QosSettings deep;
  deep.history_depth = 5000;
  fusion::test::Injector<msg::GnssRaw> raw_out(p, "tc/gnss_raw", deep);
  ASSERT_TRUE(raw_out.waitMatched(2, 30s)) << launch.log();
  ASSERT_TRUE(fusion::runtime::waitFor([&] { return raw_t.load() > 0; }, 30s)) << launch.log();
  auto raw = [&](Kind k, long i, int64_t t) {
    msg::GnssRaw s;
    {
      std::lock_guard<std::mutex> lock(m);
      s = last;  // the receiver's own satellites, then spoilt
    }
    s.header().stamp_ns(t);
    if (s.satellites().empty()) s.satellites().resize(1);
    auto& sat = s.satellites()[0];
    if (k == kNotFinite) sat.pseudorange_m(i % 2 ? kInf : -kInf);
    if (k == kHuge) {
      if (i % 2)
        sat.sat_position_ecef_m(v3(1e12, 0, 0));
      else
        s.satellites().resize(129 + static_cast<std::size_t>(i % 8));  // > max_satellites
    }
    if (k == kBadCov) sat.pseudorange_variance_m2(-1.0 - static_cast<double>(i));
    return s;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const Flood f = flood(raw_out, "gnss", raw_t, raw, [&] {
    std::lock_guard<std::mutex> lock(m);
    return last;
  });
  const double flood_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int64_t data_at_end = raw_t.load();
  const auto st = launch.wait(150s);
  ASSERT_TRUE(st) << "the vehicle did not end";
  const std::string log = launch.log();
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << log;
  EXPECT_EQ(f.failed, 0);
  EXPECT_EQ(f.unacknowledged, 0);
  std::printf("flood: %ld raw epochs in %.1f s of wall time (vehicle at t = %.1f s of data)\n",
              kPerType, flood_s, data_at_end * 1e-9);
  ASSERT_LT(data_at_end, 155'000'000'000) << "the flood ended after the vehicle's data: too slow";
  const auto counts = fusion::test::runSummary(log, "sync");
  auto n = [&](const std::string& what) {
    return counts.count("gnss_raw_" + what) ? counts.at("gnss_raw_" + what) : 0;
  };
  for (int k : {kNotFinite, kHuge, kBadCov, kAhead, kForeign})
    EXPECT_EQ(n(kCounter[k]), f.sent[k]) << "gnss_raw_" << kCounter[k] << "\n" << log;
  EXPECT_EQ(n("backwards") + n("duplicate") + n("late"), f.sent[kBehind] + f.sent[kCopy]) << log;
  for (int k = 0; k < kCopy; ++k)
    std::printf("%s %ld, ", kCounter[k], f.sent[k]);
  std::printf("copies %ld\n", f.sent[kCopy]);
  for (const char* est : {"tight", "loose"}) {
    const std::string file = std::string("/tight_coupling/nav_") + est + ".csv";
    EXPECT_EQ(fusion::test::readFile(root + file),
              fusion::test::readFile(root + "/reference" + file))
        << est << " estimates differ from the run without the flood";
    long rows = 0;
    EXPECT_EQ(nonFiniteEstimates(root + file, &rows), 0) << est;
    EXPECT_GT(rows, 100) << est;
  }
  if (!HasFailure()) fsys::remove_all(root);
}
