#pragma once
// The local filter of the federated design as a pure unit (docs/DESIGN.md, "Time contract"): a
// strapdown INS with its error-state EKF (nav::InsEkf), aligned by nav::Alignment, aided by the
// GNSS fix, the receiver's raw ranges (gnss::fuseRanges), the magnetometer heading and the ground
// vehicle's non-holonomic constraint, fed one ordered sample stream. Every decision is here: the
// order of events in sample time (measurements at their own stamps, the constraint and the
// publication on exact grids), the aiding checks (disturbed field, frozen receiver, silent
// sensor, IMU noise against the samples' covariance, gaps), the wait at a fusion-reset master's
// grid time for its command, and the start from the master's fused state when rejoining a
// running vehicle. The outputs depend on the stream's contents alone, never on arrival timing.
//
// The ins_filter component only adapts it: it turns messages into Samples and Commands, gives
// the unit a LocalFilterHost (publishing, counters, log, problems), and owns the one wall-clock
// rule -- a master that sends nothing for master_timeout_s is presumed dead (presumeMasterDead).

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fusion/gnss/tight_coupling.hpp"
#include "fusion/ins/filter_status.hpp"
#include "fusion/nav/aiding_checks.hpp"
#include "fusion/nav/alignment.hpp"
#include "fusion/nav/federated.hpp"
#include "fusion/nav/imu_noise_check.hpp"
#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/ins_smoother.hpp"
#include "fusion/nav/ins_timeline.hpp"
#include "fusion/nav/magnetic_disturbance.hpp"
#include "fusion/nav/motion_history.hpp"

namespace fusion::ins {

using nav::Mat3;
using nav::Vec3;

struct LocalFilterConfig {
  nav::InsEkfConfig ekf;
  nav::AlignmentConfig alignment;
  std::optional<nav::wgs84::Geodetic> given_position;  // position_source: param
  bool use_gnss = false, use_gnss_raw = false, use_mag = false, use_nhc = false;
  gnss::TightCouplingConfig tight_coupling;
  int64_t publish_period_ns = 100'000'000;  // the NavState grid
  int64_t nhc_period_ns = 100'000'000;      // the non-holonomic constraint's grid
  double nhc_sigma_mps = 0.1, nhc_vertical_sigma_mps = 0.1;
  double frozen_speed_mps = 0.5;  // a repeated fix above this speed is a frozen receiver
  double gnss_position_std_floor_m = 0, gnss_velocity_std_floor_mps = 0;
  int64_t gnss_velocity_delay_ns = 0;  // the receiver's velocity is for t - delay
  double declination_rad = 0, mag_heading_variance_rad2 = 0;
  nav::MagneticDisturbanceConfig field;
  int64_t aiding_timeout_ns = 2'000'000'000;  // silent aiding
  double max_imu_gap_s = 0.1;                 // a longer interval is a gap, bridged
  double imu_gap_accel_std_mps2 = 0, imu_gap_rate_std_radps = 0;
  int64_t master_period_ns = 0;  // a fusion-reset master's grid; 0: none waited for
  bool rejoin = false;           // rejoining: start from the master's fused state (fused())
  int64_t rejoin_window_ns = 0;  // the sensor stream kept meanwhile
  bool smoother_records = false;
};

/// One receiver epoch of raw ranges, each corrected already (gnss::correctedObservation).
using RawEpoch = std::vector<gnss::RangeObservation>;

/// A GNSS fix as received (lat, lon and height exactly as sent: the frozen-receiver test compares
/// them bit for bit).
struct GnssFix {
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  Mat3 position_covariance_ned = Mat3::Zero();
  Vec3 velocity_ned_mps = Vec3::Zero();
  Mat3 velocity_covariance_ned = Mat3::Zero();
};

/// One sample of the ordered stream.
struct Sample {
  enum class Kind { kImu, kMag, kGnss, kGnssRaw, kNone };
  Kind kind = Kind::kNone;
  int64_t t_ns = 0;
  nav::InertialSample imu;                       // kImu
  double gyro_variance = 0, accel_variance = 0;  // kImu: the sample's own (first diagonal)
  Vec3 mag_uT = Vec3::Zero();                    // kMag
  GnssFix fix;                                   // kGnss
  std::shared_ptr<const RawEpoch> raw;           // kGnssRaw
};

/// The master's command for one grid time (FusionCommand).
struct Command {
  int64_t t_ns = 0;
  bool reset = false;      // mode 1: reset to `fused`; else no reset at t_ns
  nav::NavEstimate fused;  // when reset and `invalid` is empty
  std::string invalid;     // a reset that cannot be used: why (refused when it is applied)
  std::string source;      // the master's name, for the texts
};

/// What the filter needs of the component that runs it.
class LocalFilterHost {
 public:
  virtual ~LocalFilterHost() = default;
  /// A publication grid time: the filter's state (LocalFilter::ekf()) is exactly at t_ns.
  virtual void estimate(int64_t t_ns) = 0;
  /// A grid time before the filter aligned: "no estimate at t_ns".
  virtual void noEstimate(int64_t t_ns) = 0;
  /// One health sample: an update's decision (r) or an event (a silent sensor, a gap).
  virtual void status(int64_t t_ns, uint8_t status, const std::string& detail,
                      const nav::MeasurementResult* r) = 0;
  /// A smoother record (only with LocalFilterConfig::smoother_records).
  virtual void record(const nav::SmootherRecord& r) = 0;
  virtual void info(const std::string& text) = 0;
  virtual void warn(const std::string& text) = 0;
  virtual int64_t& counter(const std::string& name) = 0;
  virtual void setProblem(const std::string& key, const std::string& text) = 0;
  virtual void clearProblem(const std::string& key) = 0;
  /// The silent aiding sensors changed: "" none, else e.g. "gnss silent mag silent ".
  virtual void silentAiding(const std::string& which) = 0;
};

class LocalFilter {
 public:
  static constexpr int64_t kNone = INT64_MIN;

  /// Validates nothing: the configuration comes from a checked schema.
  LocalFilter(const LocalFilterConfig& config, LocalFilterHost& host);

  /// The next sample of the ordered stream.
  void push(const Sample& s);
  /// The master's command. Ignored (counted) when no fusion-reset master is configured.
  void command(const Command& c);
  /// The master's newest fused estimate (rejoining only; the rest ignored).
  void fused(const nav::NavEstimate& e);
  /// The grid time the filter waits at for the master's command, or kNone.
  int64_t awaiting() const { return awaiting_; }
  /// The master has sent nothing for the host's wall-clock bound while the filter waited: go on
  /// without resets until a command comes again.
  void presumeMasterDead();
  /// Nothing held: not waiting for the master, no sample kept for later.
  bool settled() const { return awaiting_ == kNone && inbox_.empty(); }
  /// End-of-run verdicts, as problems: never aligned, an aiding sensor never used.
  void endOfRun();

  const nav::InsEkf& ekf() const { return ekf_; }
  uint64_t accepted() const { return accepted_; }
  uint64_t rejected() const { return rejected_; }
  uint32_t resets() const { return resets_; }
  uint32_t recentred() const { return recentred_; }
  const LocalFilterConfig& config() const { return config_; }

 private:
  struct Pending {  // an aiding sample waiting for the IMU stream to reach its stamp
    int64_t t;
    Sample s;
  };
  static constexpr int64_t kNever = INT64_MAX;
  static constexpr int64_t kMaxMarkerHoleNs = 60'000'000'000;  // publishMarkersUpTo
  static constexpr std::size_t kMaxEarlyCommands = 1000;       // early_
  static constexpr int kGnss = 0, kGnssRaw = 1, kMag = 2, kAidingSensors = 3;

  bool process(const Sample& s);
  void drain();
  void keepForRejoin(const Sample& s);
  void tryRejoin();
  void endRejoin();
  void onMeasurement(const Sample& s);
  void apply(const Sample& s);
  void checkImuNoise(const Sample& s);
  bool onImu(const Sample& s);
  bool advance(int64_t t_k);
  void propagateTo(int64_t t);
  void align(int64_t t, const nav::InertialSample& s);
  void startFromAlignment(const nav::InertialSample& held);
  void publishMarkersUpTo(int64_t t);
  void warnNotAligned(int64_t t);
  bool waitForMaster(int64_t t);
  void applyCommand(const Command& c);
  void onMag(int64_t t, const Vec3& m_b);
  void logMagReference();
  void onGnss(int64_t t, const GnssFix& g);
  void onGnssRaw(int64_t t, const RawEpoch& obs);
  void onNhc(int64_t t);  // the constraint at its grid time t
  void recordBegin(int64_t t);
  void recordEnd(int64_t t, bool output);
  void report(int64_t t, Aid aid, const nav::MeasurementResult& r);
  void status(int64_t t, uint8_t status, const std::string& detail,
              const nav::MeasurementResult* r = nullptr) {
    host_.status(t, status, detail, r);
  }
  void checkSilentAiding(int64_t t);
  void aidingHeard(int64_t t, int k);
  void updateSilentAiding();
  void publish(int64_t t);
  int64_t& counter(FilterCount c) { return host_.counter(filterCountName(c)); }
  int64_t& counter(Aid a, AidCount c) { return host_.counter(aidCountName(a, c)); }

  LocalFilterConfig config_;
  LocalFilterHost& host_;
  nav::InsEkf ekf_;
  nav::Alignment align_;
  nav::ImuNoiseCheck noise_check_;
  nav::FrozenFixCheck frozen_;
  nav::MagneticDisturbance field_test_;       // bounds, and the reference field with its tolerances
  nav::MotionHistory motion_{2'000'000'000};  // > the largest gnss_velocity_delay_s
  nav::InsTimeline tl_;       // after alignment: the state's instant between IMU samples
  nav::InertialSample prev_;  // the last IMU sample before alignment
  nav::SmootherRecord rec_;
  std::deque<Pending> pending_;  // aiding samples ahead of the state, in stamp order
  std::deque<Sample> inbox_;     // input held while waiting for the master
  int64_t first_imu_t_ = kNone, awaiting_ = kNone, next_publish_ = 0, next_nhc_ = 0;
  int64_t next_align_warn_ns_ = 0;
  bool master_presumed_dead_ = false;
  std::map<int64_t, Command> early_;  // commands for grid times the filter has not reached
  bool rejoin_ = false;               // rejoining a running vehicle, not started yet
  std::deque<Sample> rejoin_buf_;     // the sensor stream kept while rejoining
  std::optional<nav::NavEstimate> rejoin_fused_;  // the newest fused estimate not used yet
  int late_logged_ = 0;
  uint64_t accepted_ = 0, rejected_ = 0;
  gnss::RangeRefusals raw_refusals_;  // per satellite, for the tight coupling's re-acquisition
  uint32_t resets_ = 0, recentred_ = 0;
  struct Aiding {  // silent aiding: one monitor per sensor, in the order of the health message
    const char* name;
    nav::AidingMonitor monitor;
  };
  Aiding aiding_[kAidingSensors] = {{"gnss", nav::AidingMonitor()},
                                    {"gnss_raw", nav::AidingMonitor()},
                                    {"mag", nav::AidingMonitor()}};
};

}  // namespace fusion::ins
