#pragma once
// The gnss driver's class (gnss.cpp: the sources sim, replay and rinex, and the publishing;
// gnss_receiver.cpp: a receiver's stream, ubx, rtcm3 and nmea; gnss_ros.cpp: ros2 and mcap).
// The schema is gnss_spec.cpp's, the conversions gnss_convert.cpp's. Only the driver's files
// include it.
#include <cmath>
#include <deque>

#include "../common/byte_source.hpp"
#include "../common/driver.hpp"
#include "../common/ros2_convert.hpp"
#include "../common/wire_eigen.hpp"
#include "fusion/gnss/receiver_stream.hpp"
#include "fusion/nav/wgs84.hpp"
#include "fusion/scenario/scenario.hpp"
#include "gnss_driver.hpp"

namespace fusion::components::gnss_driver {

class GnssDriver : public PublishingDriver<msg::GnssFix> {
 public:
  static runtime::ComponentSpec describe() { return gnss_driver::describe(); }

  void configure() override;

  void stop() override;

 private:
  // ---- source ros2 (on the strand) ----
  void configureRos();
  // ---- source mcap: a run.mcap's GnssFix read as its gnss.csv, or NavSatFix (+ velocity) as
  // from ROS 2 ----
  void configureMcap();
  // The next fix of the NavSatFix (and velocity) messages, paired as from ROS 2; false at the end.
  bool produceMcap(int64_t* available_ns);

  // A 3x3 block of a ROS covariance (row-major, ENU) in NED, or `fallback` (diagonal of
  // standard deviations) when it is unknown or not provided; false when malformed.
  bool rosCovariance(const std::array<double, 9>& c, bool diagonal_only,
                     const Eigen::Vector3d& fallback, Eigen::Matrix3d* P);
  void fixFromRos(const std::string& topic, const sensor_msgs::msg::NavSatFix& m);
  void velocityFromRos(const std::string& topic,
                       const geometry_msgs::msg::TwistWithCovarianceStamped& m);
  void attachVelocity();
  // The paired fix: published at once from ROS 2, queued for produceMcap from a file.
  void publishRosFix();

  // The sources whose epochs the driver solves (and publishes raw).
  bool raw_source() const;
  void startRaw();
  void copySolverCounters();

  void configureRinex();

  // ---- sources ubx, rtcm3, nmea: a receiver's stream (core/gnss receiver_stream.hpp) from a
  // file, a serial device or a TCP server (components/common byte_source.hpp) ----
  bool receiver_source() const;
  gnss::ReceiverProtocol protocol() const;
  void configureReceiver();
  static constexpr int kLeapSecondsSince2017 = 18;
  // approximate_date "YYYY/MM/DD" -> its GPS week, 0 for "".
  int referenceWeek(const std::string& date) const;

  bool produceReceiver(int64_t* available_ns);

  void configureConstellation(const sim::GnssSimConfig& g);

  // The injected outages: true when t_ns falls in one (the epoch is dropped); logs where each
  // starts and ends.
  bool droppedByOutage(int64_t t_ns);

  // One receiver epoch: the single-point solution (the fix, when valid) and the raw record.
  void solveEpoch(const gnss::ObsEpoch& e, int64_t rx_ns, const std::string& where);

  // A scenario with a constellation: the receiver's epochs along the true trajectory (its sample
  // times, latency and outages from the scenario), solved like a RINEX epoch.
  bool produceConstellation(int64_t* available_ns);

  bool produce(int64_t* available_ns) override;
  void publishPrepared() override;
  bool closePublisher(int64_t timeout_ns) override;
  bool drainPublisher(int64_t timeout_ns) override;
  // A data-paced replay is lossless on both of its topics: without flow control on the raw one
  // its epochs outran a reader in another process (a recorder there lost 72 % of them).
  void setFlowControl() override;
  // Streaming starts when the fixes' readers matched; the raw topic's readers must have matched
  // too when the launch file has any (else a reader in another process misses the first epochs
  // of a fast replay: a recorder there lost 64 % of them).
  int publisherMatched() const override;
  uint64_t flowTimeouts() const override {
    return out_.flowTimeouts() + (raw_source() ? raw_.flowTimeouts() : 0);
  }

  msg::GnssFix msg_;
  Fix fix_;  // the prepared fix
  // Source ros2: a fix waiting for its velocity, and the newest velocity.
  bool with_velocity_ = false, pending_ = false, have_vel_ = false;
  int64_t vel_tolerance_ns_ = 0, vel_t_ = 0;
  Eigen::Vector3d vel_ned_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d vel_cov_ = Eigen::Matrix3d::Identity();
  RowOptions rows_;
  std::string last_fault_;
  EpochWindows outages_, limits_;  // outages_s, few_satellites_s
  std::optional<sim::GnssSim> sim_;
  std::unique_ptr<sensorlog::RowSource> table_;
  // source mcap with NavSatFix: the file, the fixes paired and waiting, the one prepared
  std::unique_ptr<McapTopics> mcap_;
  std::deque<Fix> ready_;
  Fix prepared_;
  std::vector<double> row_;
  // source sim with a constellation
  std::optional<gnss::ConstellationSim> sky_;
  sim::GnssSimConfig sc_gnss_;
  sim::TrajectoryConfig sim_trajectory_;
  int last_limit_ = -1;
  // source rinex (and a constellation: its raw records and solutions)
  int raw_readers_expected_ = 0;
  runtime::Publisher<msg::GnssRaw> raw_;
  gnss::RinexObs obs_;
  SppReceiver rx_;
  std::size_t next_epoch_ = 0;
  int leap_ = 0;
  int64_t time_offset_ns_ = 0;
  bool no_fix_reported_ = false;
  // sources ubx, rtcm3, nmea
  std::unique_ptr<ByteSource> bytes_;
  std::optional<gnss::ReceiverStream> stream_;
  std::vector<gnss::ReceiverEvent> events_;
  std::size_t next_event_ = 0;
  int reference_week_ = 0;
  uint64_t ephemerides_ = 0;
  bool want_klobuchar_ = false, leap_from_stream_ = false, from_file_ = false;
};

}  // namespace fusion::components::gnss_driver
