// libFuzzer harness: the deserialization of every wire type, as a reader does it for a sample
// that arrives from the network. The first byte selects the type, the rest is the serialized
// payload (CDR, with its 4-byte encapsulation header). A payload must deserialize or be refused
// (false, and flagged for the reader to drop); a decoded sample is then printed (`fusion echo`),
// checked as the synchronizer checks a sensor sample, and serialized again. Anything else (an
// exception out of deserialize, a crash, a huge allocation) is a finding: it would take down the
// reader's process.
//
// FUZZ_WIRE_SEEDS=DIR: LLVMFuzzerInitialize writes one seed per type into DIR (a sample with
// every field set) and the run goes on; the committed corpus was made so.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fusion/runtime/wire_types.hpp"
#include "fusion/sensors/sample_check.hpp"
#include "fusion_msgsPubSubTypes.h"
#include "wire_support.hpp"  // core/runtime/src: the type support readers use

namespace {

namespace msg = fusion::msg;
using eprosima::fastrtps::rtps::SerializedPayload_t;

std::array<double, 3> arr(const msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}

void check(const msg::Imu& m) {
  (void)fusion::sensors::checkImu(arr(m.angular_rate_radps()), arr(m.specific_force_mps2()),
                                  m.angular_rate_covariance(), m.specific_force_covariance(),
                                  m.temperature_c(), {});
}
void check(const msg::MagneticField& m) {
  (void)fusion::sensors::checkMag(arr(m.field_uT()), m.covariance(), {});
}
void check(const msg::GnssFix& m) {
  (void)fusion::sensors::checkGnssFix(m.lat_deg(), m.lon_deg(), m.alt_m(),
                                      arr(m.velocity_ned_mps()), m.position_covariance_ned(),
                                      m.velocity_covariance_ned(), {});
}
void check(const msg::GnssRaw& m) {
  for (const auto& s : m.satellites())
    (void)fusion::sensors::checkRawSatellite(
        {s.pseudorange_m(), s.pseudorange_variance_m2(), s.range_rate_mps(),
         s.range_rate_variance_m2ps2(), arr(s.sat_position_ecef_m()),
         arr(s.sat_velocity_ecef_mps()), s.sat_clock_bias_m()});
}
void check(const msg::SyncedBatch& b) {
  for (const auto& m : b.samples()) {
    for (const auto& s : m.imu())
      check(s);
    for (const auto& s : m.mag())
      check(s);
    for (const auto& s : m.gnss())
      check(s);
    for (const auto& s : m.gnss_raw())
      check(s);
  }
}
template <class T>
void check(const T&) {}

// Through the runtime's own type support (wire_support.hpp), as a reader takes a sample: its
// deserialize() must never throw, and must flag the sample it refuses.
template <class T>
void decode(const uint8_t* data, size_t size) {
  const char* name = fusion::runtime::WireTraits<T>::name;
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type(
      fusion::runtime::makeTypeSupport(name));
  SerializedPayload_t payload(static_cast<uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  std::shared_ptr<void> sample = fusion::runtime::makeSample(name);
  (void)fusion::runtime::takeUndecodable();
  const bool ok = type->deserialize(&payload, sample.get());
  if (fusion::runtime::takeUndecodable() == ok) std::abort();  // refused but not flagged
  if (!ok) return;
  const T& s = *static_cast<const T*>(sample.get());
  (void)fusion::runtime::formatSample(name, &s);
  check(s);
  SerializedPayload_t out(type->getSerializedSizeProvider(sample.get())());
  (void)type->serialize(sample.get(), &out);
}

template <class T, class PubSub>
void seed(const std::string& dir, uint8_t index, T sample) {
  PubSub type;
  SerializedPayload_t out(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &out)) return;
  std::ofstream f(dir + "/" + std::to_string(index) + ".bin", std::ios::binary);
  f.put(static_cast<char>(index));
  f.write(reinterpret_cast<const char*>(out.data), out.length);
}

msg::Header header() {
  msg::Header h;
  h.stamp_ns(12'345'678'900);
  h.seq(42);
  h.source("imu");
  h.frame_id("body");
  return h;
}
msg::Vector3 v3(double x, double y, double z) {
  msg::Vector3 v;
  v.x(x);
  v.y(y);
  v.z(z);
  return v;
}

void writeSeeds(const std::string& dir) {
  msg::Imu imu;
  imu.header(header());
  imu.angular_rate_radps(v3(0.01, -0.02, 0.3));
  imu.specific_force_mps2(v3(0.1, 0.2, -9.81));
  imu.angular_rate_covariance({1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 1e-6});
  imu.temperature_c(21.5);
  msg::MagneticField mag;
  mag.header(header());
  mag.field_uT(v3(20, 1, 44));
  msg::GnssFix fix;
  fix.header(header());
  fix.lat_deg(47.4);
  fix.lon_deg(8.5);
  fix.alt_m(488);
  fix.fix_type(3);
  msg::GnssRaw raw;
  raw.header(header());
  raw.gps_week(2300);
  raw.satellites().resize(3);
  raw.satellites()[1].prn(7);
  raw.satellites()[1].pseudorange_m(2.2e7);
  msg::RawSensorSample adc;
  adc.header(header());
  adc.digital_levels({1, -2, 32767, -32768, 0, 5});
  msg::SyncedBatch sync;
  sync.header(header());
  sync.samples().resize(2);
  sync.samples()[0].header(header());
  sync.samples()[0].stream("imu");
  sync.samples()[0].imu().push_back(imu);
  sync.samples()[1].header(header());
  sync.samples()[1].stream("gnss");
  sync.samples()[1].gnss().push_back(fix);
  msg::NavState nav;
  nav.header(header());
  nav.estimator_id("local_gnss");
  nav.state_dim(3);
  nav.covariance(std::vector<double>(9, 0.5));
  msg::Heading heading;
  heading.header(header());
  msg::FilterHealth health;
  health.header(header());
  health.detail("local_mag isolated");
  msg::FusionCommand cmd;
  cmd.header(header());
  cmd.target("local_gnss");
  msg::Heartbeat hb;
  hb.header(header());
  hb.counter_names({"imu_rejected_not_finite"});
  hb.counter_values({3});
  seed<msg::Imu, msg::ImuPubSubType>(dir, 0, imu);
  seed<msg::MagneticField, msg::MagneticFieldPubSubType>(dir, 1, mag);
  seed<msg::GnssFix, msg::GnssFixPubSubType>(dir, 2, fix);
  seed<msg::GnssRaw, msg::GnssRawPubSubType>(dir, 3, raw);
  seed<msg::RawSensorSample, msg::RawSensorSamplePubSubType>(dir, 4, adc);
  seed<msg::SyncedBatch, msg::SyncedBatchPubSubType>(dir, 5, sync);
  seed<msg::NavState, msg::NavStatePubSubType>(dir, 6, nav);
  seed<msg::Heading, msg::HeadingPubSubType>(dir, 7, heading);
  seed<msg::FilterHealth, msg::FilterHealthPubSubType>(dir, 8, health);
  seed<msg::FusionCommand, msg::FusionCommandPubSubType>(dir, 9, cmd);
  seed<msg::Heartbeat, msg::HeartbeatPubSubType>(dir, 10, hb);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("FUZZ_WIRE_SEEDS")) writeSeeds(dir);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const uint8_t* p = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 11) {
    case 0:
      decode<msg::Imu>(p, n);
      break;
    case 1:
      decode<msg::MagneticField>(p, n);
      break;
    case 2:
      decode<msg::GnssFix>(p, n);
      break;
    case 3:
      decode<msg::GnssRaw>(p, n);
      break;
    case 4:
      decode<msg::RawSensorSample>(p, n);
      break;
    case 5:
      decode<msg::SyncedBatch>(p, n);
      break;
    case 6:
      decode<msg::NavState>(p, n);
      break;
    case 7:
      decode<msg::Heading>(p, n);
      break;
    case 8:
      decode<msg::FilterHealth>(p, n);
      break;
    case 9:
      decode<msg::FusionCommand>(p, n);
      break;
    default:
      decode<msg::Heartbeat>(p, n);
      break;
  }
  return 0;
}
