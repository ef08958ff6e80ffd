#pragma once
// What the built-in dashboard shows, kept from the vehicle's streams: each estimator's position
// in a local ENU frame with its 2-sigma horizontal ellipse and a bounded path (track.hpp), its
// state (aligning or estimating, fused / isolated / probation by the master, resets); each
// aiding's last NIS against its gate; every component's health and counters; the warnings as
// they come; the data time and each estimator's lag behind it; the truth of a simulated run.
// Given as two JSON documents (the live_view's /live/dashboard and /live/tracks channels, whose
// JSON Schemas are dashboardSchema() and tracksSchema()). Pure: typed inputs, no DDS.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "fusion/live/track.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fusion::live {

struct DashboardConfig {
  std::size_t history_points = 2000;  // per path (estimator or truth)
  double ellipse_sigma = 2.0;
  std::size_t max_warnings = 100;  // the newest kept
};

struct EstimateInput {
  std::string estimator;  // the publisher's instance name
  int64_t t_ns = 0;
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  double P_ned[3][3] = {};  // position covariance, NED, m²
  double speed_mps = 0;
  double yaw_rad = 0;  // heading, clockwise from north
  uint32_t resets = 0, recentred = 0;
};

struct HealthInput {
  std::string instance;
  int64_t t_ns = 0;
  int status = 0;  // 0 ok, 1 degraded, 2 failed
  double nis = 0;
  uint32_t dof = 0;
  bool accepted = false;
  uint64_t accepted_total = 0, rejected_total = 0;
  std::string detail;
  double gate = 0;           // the filter's chi-square gate at dof (0: unknown)
  bool from_master = false;  // an integration filter's: detail names the locals it used
};

struct HeartbeatInput {
  std::string instance, type;
  int status = 0;
  std::string message;
  std::vector<std::pair<std::string, int64_t>> counters;
};

class Dashboard {
 public:
  struct Warning {
    uint64_t seq;  // 1, 2, ...: a page appends those after the last it has
    int64_t t_ns;
    std::string source, text;
  };
  explicit Dashboard(DashboardConfig config = {}) : config_(config) {}
  /// The local frame's origin (else the first position seen).
  void setOrigin(const nav::wgs84::Geodetic& origin);
  void estimate(const EstimateInput& e);
  /// A "no estimate" marker (aligning) at t_ns.
  void noEstimate(const std::string& estimator, int64_t t_ns);
  void health(const HealthInput& h);
  void heartbeat(const HeartbeatInput& h);
  /// The newest sample time of a sensor stream: the data time is the newest of all.
  void sensorTime(int64_t t_ns);
  /// A simulated run's true position at t_ns (given ahead of time: shown up to the data time).
  void truth(int64_t t_ns, const nav::wgs84::Geodetic& p);
  void warning(int64_t t_ns, const std::string& source, const std::string& text);

  /// The state document; `server` is merged in as the "server" member (a JSON object).
  std::string stateJson(const std::string& server_json) const;
  /// Every path's kept points.
  std::string tracksJson() const;
  /// The local frame's origin, once known.
  bool origin(nav::wgs84::Geodetic* out) const {
    if (has_origin_) *out = origin_;
    return has_origin_;
  }
  /// The kept warnings newer than `seq`.
  std::vector<Warning> warningsAfter(uint64_t seq) const;
  int64_t dataTimeNs() const { return data_time_ns_; }
  uint64_t changes() const { return changes_; }

  static std::string stateSchema();
  static std::string tracksSchema();

 private:
  struct Estimator {
    EstimateInput last;
    bool has_estimate = false;
    int64_t marker_t_ns = INT64_MIN;
    double e_m = 0, n_m = 0, u_m = 0;
    Track track;
    int64_t last_reset_t_ns = INT64_MIN;
    std::string fusion = "";  // fused, isolated, probation, dead, not fused (master's view)
    std::string fusion_detail;
  };
  struct Aid {
    double nis = 0, gate = 0;
    uint32_t dof = 0;
    bool accepted = false;
    int64_t t_ns = 0;
    uint64_t accepted_n = 0, rejected_n = 0;
    std::string detail;
  };
  bool locate(double lat_deg, double lon_deg, double alt_m, double* e, double* n, double* u);
  Estimator& estimator(const std::string& name);
  void applyMasterDetail(const std::string& detail);

  DashboardConfig config_;
  bool has_origin_ = false;
  nav::wgs84::Geodetic origin_;
  std::map<std::string, Estimator> estimators_;
  std::map<std::string, std::map<std::string, Aid>> aids_;  // instance -> aiding source
  std::map<std::string, HeartbeatInput> health_;
  std::map<std::string, HealthInput> filter_health_;
  std::vector<TrackPoint> truth_;  // all of it, given ahead; decimated when drawn
  std::vector<Warning> warnings_;
  uint64_t warning_seq_ = 0, changes_ = 0;
  int64_t data_time_ns_ = INT64_MIN;
};

}  // namespace fusion::live
