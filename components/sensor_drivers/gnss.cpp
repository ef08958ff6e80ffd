// gnss: the GNSS receiver driver. Sources: sim (a scenario's receiver, with latency, outages and
// injected faults, each logged when it starts) or replay (a sensor-log folder's gnss.csv, or any
// table such as RTKLIB's .pos through a column mapping). Publishes GnssFix with covariance.
#include <cmath>

#include "driver.hpp"
#include "fusion/runtime/scenario.hpp"

namespace fusion::components {
namespace {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::QosRole;

const std::vector<std::string> kFields = {"lat",    "lon",    "alt",      "vel_n",   "vel_e",
                                          "vel_d",  "std_n",  "std_e",    "std_d",   "std_vn",
                                          "std_ve", "std_vd", "fix_type", "num_sats"};

class GnssDriver : public PublishingDriver<msg::GnssFix> {
 public:
  static ComponentSpec describe() {
    ComponentSpec s;
    s.summary = "GNSS driver: simulated or replayed fixes -> GnssFix with covariance";
    s.params = commonParams("gnss", {"sim", "replay"}, kFields);
    s.check = checkSource;
    auto more = std::vector<ParamSpec>{
        ParamSpec::DoubleList("pos_std_m", {2, 2, 4})
            .size(3)
            .range(1e-6, 1e6)
            .withUnit("m")
            .doc("N E D standard deviations when the file has none"),
        ParamSpec::DoubleList("vel_std_mps", {0.1, 0.1, 0.2})
            .size(3)
            .range(1e-6, 1e6)
            .withUnit("m/s")
            .doc("N E D velocity standard deviations when the file has none"),
        ParamSpec::String("vertical_velocity", "down")
            .oneOf({"down", "up"})
            .doc("sign convention of the vel_d column (RTKLIB: up)"),
        ParamSpec::String("altitude", "ellipsoidal")
            .oneOf({"ellipsoidal", "msl"})
            .doc("what the alt column is; msl adds geoid_height_m"),
        ParamSpec::Double("geoid_height_m", 0.0)
            .range(-120, 100)
            .withUnit("m")
            .doc("geoid undulation N: h = H_msl + N"),
        ParamSpec::Bool("rtklib_quality", false)
            .doc("fix_type column holds RTKLIB Q (1 fix, 2 float, 5 single)"),
        ParamSpec::DoubleList("outages_s", {})
            .range(0, 1e9)
            .doc("replay: injected outages as start, duration pairs in s after the first fix"),
    };
    s.params.insert(s.params.end(), more.begin(), more.end());
    s.topics = {{"out", Direction::kPublish, runtime::WireTraits<msg::GnssFix>::name, "gnss",
                 QosRole::kSensor, "GNSS fixes (antenna position, NED velocity)"}};
    return s;
  }

  void configure() override {
    configureCommon("gnss");
    const auto& p = params();
    out_ = advertise<msg::GnssFix>("out");
    const auto& ps = p.getDoubleList("pos_std_m");
    const auto& vs = p.getDoubleList("vel_std_mps");
    pos_std_ = Eigen::Vector3d(ps[0], ps[1], ps[2]);
    vel_std_ = Eigen::Vector3d(vs[0], vs[1], vs[2]);
    up_ = p.getString("vertical_velocity") == "up";
    alt_offset_ = p.getString("altitude") == "msl" ? p.getDouble("geoid_height_m") : 0.0;
    rtklib_q_ = p.getBool("rtklib_quality");
    const auto& o = p.getDoubleList("outages_s");
    if (o.size() % 2)
      throw estimation::ConfigError(name() + ".parameters.outages_s", "needs start, duration pairs",
                                    std::to_string(o.size()) + " values");
    for (std::size_t i = 0; i + 1 < o.size(); i += 2)
      outages_.push_back({std::llround(o[i] * 1e9), std::llround((o[i] + o[i + 1]) * 1e9)});
    if (source() == "sim") {
      const runtime::Scenario sc = runtime::loadScenarioFile(p.getString("scenario"));
      sim_.emplace(sc.trajectory, sc.gnss);
      length_ns_ = sim::Trajectory(sc.trajectory).durationNs();
      logFaults(sim_->faults());
    } else {
      const auto& units = p.getMap("units");
      auto unit = [&](const char* q, const char* def) {
        return unitFactor(q, units.count(q) ? units.at(q) : def);
      };
      const double fa = unit("angle", "deg"), fl = unit("length", "m"), fv = unit("speed", "m/s");
      std::map<std::string, std::string> native = {
          {"lat", "lat_deg"},       {"lon", "lon_deg"},       {"alt", "alt_m"},
          {"vel_n", "vel_n_mps"},   {"vel_e", "vel_e_mps"},   {"vel_d", "vel_d_mps"},
          {"std_n", "std_n_m"},     {"std_e", "std_e_m"},     {"std_d", "std_d_m"},
          {"std_vn", "std_vn_mps"}, {"std_ve", "std_ve_mps"}, {"std_vd", "std_vd_mps"},
          {"fix_type", "fix_type"}, {"num_sats", "num_sats"}};
      std::map<std::string, double> f = {
          {"lat", fa},    {"lon", fa},    {"alt", fl},     {"vel_n", fv},  {"vel_e", fv},
          {"vel_d", fv},  {"std_n", fl},  {"std_e", fl},   {"std_d", fl},  {"std_vn", fv},
          {"std_ve", fv}, {"std_vd", fv}, {"fix_type", 1}, {"num_sats", 1}};
      table_ = openTable("gnss.csv", kFields, native, f,
                         {"vel_n", "vel_e", "vel_d", "std_n", "std_e", "std_d", "std_vn", "std_ve",
                          "std_vd", "fix_type", "num_sats"});
    }
  }

 private:
  bool produce(int64_t* available_ns) override {
    for (;;) {
      if (sim_) {
        sim::GnssSample s;
        if (!sim_->next(s)) return false;
        if (s.fault != last_fault_) {
          if (!s.fault.empty())
            log().info("injected gnss fault '", s.fault, "' at t = ", s.t_ns * 1e-9, " s");
          last_fault_ = s.fault;
        }
        t_ns_ = s.t_ns;
        lat_ = s.pos.lat_rad * 180 / M_PI;
        lon_ = s.pos.lon_rad * 180 / M_PI;
        alt_ = s.pos.h_m;
        vel_ = s.v_n;
        pstd_ = s.pos_std_m;
        vstd_ = s.vel_std_mps;
        fix_ = 1;
        sats_ = 12;
        *available_ns = s.available_ns;
        return true;
      }
      if (!nextRow(*table_, t_ns_, row_)) return false;
      if (first_fix_ns_ < 0) first_fix_ns_ = t_ns_;
      bool out = false;
      for (const auto& [a, b] : outages_)
        out = out || (t_ns_ - first_fix_ns_ >= a && t_ns_ - first_fix_ns_ < b);
      if (out != in_outage_) {
        in_outage_ = out;
        log().info(out ? "injected outage: fixes dropped from t = " : "outage over at t = ",
                   std::to_string(t_ns_ * 1e-9), " s");
      }
      if (out) {
        ++dropped_outage_;
        continue;
      }
      const std::string where = table_->path() + ":" + std::to_string(table_->line());
      lat_ = row_[0];
      lon_ = row_[1];
      alt_ = row_[2] + alt_offset_;
      if (!std::isfinite(lat_) || !std::isfinite(lon_) || !std::isfinite(alt_) ||
          std::abs(lat_) > 90 || std::abs(lon_) > 360) {
        reject("bad_position", where + ": position not finite or out of range");
        continue;
      }
      vel_ = Eigen::Vector3d(row_[3], row_[4], up_ ? -row_[5] : row_[5]);
      if (!vel_.allFinite()) vel_.setConstant(NAN);  // no velocity in this fix
      bool bad_std = false;
      for (int i = 0; i < 3; ++i) {
        const double sp = row_[static_cast<std::size_t>(6 + i)];
        const double sv = row_[static_cast<std::size_t>(9 + i)];
        if ((std::isfinite(sp) && sp < 0) || (std::isfinite(sv) && sv < 0) || std::isinf(sp) ||
            std::isinf(sv))
          bad_std = true;
        pstd_[i] = std::isfinite(sp) && sp > 0 ? sp : pos_std_[i];
        vstd_[i] = std::isfinite(sv) && sv > 0 ? sv : vel_std_[i];
      }
      if (bad_std) {
        reject("bad_variance", where + ": negative or infinite standard deviation");
        continue;
      }
      const double q = row_[12];
      fix_ = !std::isfinite(q) ? 1
             : rtklib_q_       ? (q == 1   ? 3
                                  : q == 2 ? 2
                                           : 1)
                               : static_cast<int>(q);
      sats_ = std::isfinite(row_[13]) ? static_cast<int>(row_[13]) : 0;
      *available_ns = t_ns_;
      return true;
    }
  }
  void publishPrepared() override {
    msg_.header().stamp_ns(t_ns_);
    msg_.header().frame_id("antenna");
    msg_.lat_deg(lat_);
    msg_.lon_deg(lon_);
    msg_.alt_m(alt_);
    msg_.velocity_ned_mps().x(vel_.x());
    msg_.velocity_ned_mps().y(vel_.y());
    msg_.velocity_ned_mps().z(vel_.z());
    std::array<double, 9> cp{}, cv{};
    for (int i = 0; i < 3; ++i) {
      cp[static_cast<std::size_t>(4 * i)] = pstd_[i] * pstd_[i];
      cv[static_cast<std::size_t>(4 * i)] = vstd_[i] * vstd_[i];
    }
    msg_.position_covariance_ned(cp);
    msg_.velocity_covariance_ned(cv);
    msg_.fix_type(static_cast<uint8_t>(fix_));
    msg_.num_sats(static_cast<uint8_t>(sats_));
    out_.publish(msg_);
  }
  msg::GnssFix msg_;
  Eigen::Vector3d pos_std_, vel_std_, vel_, pstd_, vstd_;
  bool up_ = false, rtklib_q_ = false;
  double alt_offset_ = 0, lat_ = 0, lon_ = 0, alt_ = 0;
  int fix_ = 0, sats_ = 0;
  std::string last_fault_;
  std::vector<std::pair<int64_t, int64_t>> outages_;  // [start, end) after the first fix, ns
  int64_t first_fix_ns_ = -1, dropped_outage_ = 0;
  bool in_outage_ = false;
  std::optional<sim::GnssSim> sim_;
  std::unique_ptr<sensorlog::TableReader> table_;
  std::vector<double> row_;
  int64_t t_ns_ = 0;
};

}  // namespace
}  // namespace fusion::components

using fusion::components::GnssDriver;
FUSION_REGISTER_COMPONENT("gnss", GnssDriver)
