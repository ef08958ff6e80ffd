#include "fusion/live/dashboard.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace fusion::live {

using nlohmann::json;

namespace {
std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}
// JSON has no NaN or infinity: null.
json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
json seconds(int64_t t_ns) {
  return t_ns == INT64_MIN ? json(nullptr) : json(t_ns * 1e-9);
}
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(' ');
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(' ') - a + 1);
}
}  // namespace

void Dashboard::setOrigin(const nav::wgs84::Geodetic& origin) {
  origin_ = origin;
  has_origin_ = true;
}

bool Dashboard::locate(double lat_deg, double lon_deg, double alt_m, double* e, double* n,
                       double* u) {
  if (!std::isfinite(lat_deg) || !std::isfinite(lon_deg) || !std::isfinite(alt_m)) return false;
  const nav::wgs84::Geodetic g = nav::wgs84::fromDegrees(lat_deg, lon_deg, alt_m);
  if (!has_origin_) setOrigin(g);
  const nav::Vec3 ned = nav::wgs84::geodeticToNed(g, origin_);
  *e = ned.y();
  *n = ned.x();
  *u = -ned.z();
  return true;
}

Dashboard::Estimator& Dashboard::estimator(const std::string& name) {
  auto it = estimators_.find(name);
  if (it == estimators_.end())
    it = estimators_
             .emplace(name, Estimator{{},
                                      false,
                                      INT64_MIN,
                                      0,
                                      0,
                                      0,
                                      Track(config_.history_points),
                                      INT64_MIN,
                                      "",
                                      ""})
             .first;
  return it->second;
}

void Dashboard::estimate(const EstimateInput& in) {
  Estimator& s = estimator(in.estimator);
  double e, n, u;
  if (!locate(in.lat_deg, in.lon_deg, in.alt_m, &e, &n, &u)) return;
  if (s.has_estimate && (in.resets != s.last.resets || in.recentred != s.last.recentred))
    s.last_reset_t_ns = in.t_ns;
  s.last = in;
  s.has_estimate = true;
  s.e_m = e;
  s.n_m = n;
  s.u_m = u;
  s.track.add({in.t_ns, e, n});
  ++changes_;
}

void Dashboard::noEstimate(const std::string& name, int64_t t_ns) {
  estimator(name).marker_t_ns = t_ns;
  ++changes_;
}

void Dashboard::health(const HealthInput& h) {
  filter_health_[h.instance] = h;
  ++changes_;
  if (h.from_master) {
    applyMasterDetail(h.detail);
    return;
  }
  if (h.dof == 0) return;  // a status text (silent, back), not a measurement's result
  // The aiding source is the detail's first word: "gnss", "mag rejected: ...", "gnss_raw: ...".
  const std::string source = h.detail.substr(0, h.detail.find_first_of(" :"));
  if (source.empty()) return;
  Aid& a = aids_[h.instance][source];
  a.nis = h.nis;
  a.dof = h.dof;
  a.gate = h.gate;
  a.accepted = h.accepted;
  a.t_ns = h.t_ns;
  a.detail = h.detail;
  (h.accepted ? a.accepted_n : a.rejected_n)++;
}

// "used: a b; x: why; y: why" (core/nav federated_master.cpp), or a sentence when none was used.
void Dashboard::applyMasterDetail(const std::string& detail) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= detail.size()) {
    auto end = detail.find(';', start);
    if (end == std::string::npos) end = detail.size();
    parts.push_back(trim(detail.substr(start, end - start)));
    start = end + 1;
  }
  std::vector<std::string> used;
  if (!parts.empty() && parts[0].rfind("used:", 0) == 0) {
    std::string rest = parts[0].substr(5);
    std::size_t p = 0;
    while (p < rest.size()) {
      const auto q = rest.find(' ', p);
      const std::string w = rest.substr(p, q == std::string::npos ? std::string::npos : q - p);
      if (!w.empty()) used.push_back(w);
      if (q == std::string::npos) break;
      p = q + 1;
    }
  }
  std::map<std::string, std::string> why;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const auto c = parts[i].find(": ");
    if (c != std::string::npos) why[parts[i].substr(0, c)] = parts[i].substr(c + 2);
  }
  auto touch = [&](const std::string& name) {
    Estimator& s = estimator(name);
    const bool is_used = std::find(used.begin(), used.end(), name) != used.end();
    const auto w = why.find(name);
    s.fusion_detail = w == why.end() ? "" : w->second;
    if (is_used)
      s.fusion = "fused";
    else if (s.fusion_detail.find("recovering") != std::string::npos ||
             s.fusion_detail.find("probation") != std::string::npos)
      s.fusion = "probation";
    else if (s.fusion_detail.find("isolated") != std::string::npos ||
             s.fusion_detail.find("inconsistent") != std::string::npos)
      s.fusion = "isolated";
    else if (s.fusion_detail.rfind("dead", 0) == 0)
      s.fusion = "dead";
    else
      s.fusion = "not fused";
  };
  for (const auto& u : used)
    touch(u);
  for (const auto& [name, w] : why)
    if (std::find(used.begin(), used.end(), name) == used.end()) touch(name);
}

void Dashboard::heartbeat(const HeartbeatInput& h) {
  auto& old = health_[h.instance];
  if (h.status != 0 && !h.message.empty() && (h.message != old.message || old.status == 0))
    warning(data_time_ns_, h.instance, h.message);
  old = h;
  ++changes_;
}

void Dashboard::sensorTime(int64_t t_ns) {
  if (t_ns > data_time_ns_) {
    data_time_ns_ = t_ns;
    ++changes_;
  }
}

void Dashboard::truth(int64_t t_ns, const nav::wgs84::Geodetic& p) {
  if (!has_origin_) setOrigin(p);
  const nav::Vec3 ned = nav::wgs84::geodeticToNed(p, origin_);
  truth_.push_back({t_ns, ned.y(), ned.x()});
}

void Dashboard::warning(int64_t t_ns, const std::string& source, const std::string& text) {
  // A problem is logged and shown in the heartbeat too: once in the list.
  const std::size_t from = warnings_.size() > 20 ? warnings_.size() - 20 : 0;
  for (std::size_t i = from; i < warnings_.size(); ++i)
    if (warnings_[i].source == source && warnings_[i].text == text) return;
  warnings_.push_back({++warning_seq_, t_ns, source, text});
  if (warnings_.size() > config_.max_warnings)
    warnings_.erase(
        warnings_.begin(),
        warnings_.begin() + static_cast<std::ptrdiff_t>(warnings_.size() - config_.max_warnings));
  ++changes_;
}

std::vector<Dashboard::Warning> Dashboard::warningsAfter(uint64_t seq) const {
  std::vector<Warning> out;
  for (const auto& w : warnings_)
    if (w.seq > seq) out.push_back(w);
  return out;
}

std::string Dashboard::stateJson(const std::string& server_json) const {
  json est = json::array();
  for (const auto& [name, s] : estimators_) {
    json o = {{"name", name}};
    const bool aligning = !s.has_estimate || s.marker_t_ns > s.last.t_ns;
    o["state"] = s.has_estimate ? (aligning ? "no estimate" : "estimating") : "aligning";
    o["fusion"] = s.fusion;
    o["fusion_detail"] = s.fusion_detail;
    if (s.has_estimate) {
      const auto& p = s.last.P_ned;
      const Ellipse el = sigmaEllipse(p[1][1], p[0][0], p[0][1], config_.ellipse_sigma);
      o["t_s"] = seconds(s.last.t_ns);
      o["lag_s"] =
          data_time_ns_ == INT64_MIN ? json(nullptr) : json((data_time_ns_ - s.last.t_ns) * 1e-9);
      o["e_m"] = num(s.e_m);
      o["n_m"] = num(s.n_m);
      o["u_m"] = num(s.u_m);
      o["lat_deg"] = num(s.last.lat_deg);
      o["lon_deg"] = num(s.last.lon_deg);
      o["alt_m"] = num(s.last.alt_m);
      o["speed_mps"] = num(s.last.speed_mps);
      o["yaw_deg"] = num(s.last.yaw_rad * 180.0 / M_PI);
      o["sigma_e_m"] = num(std::sqrt(std::max(p[1][1], 0.0)));
      o["sigma_n_m"] = num(std::sqrt(std::max(p[0][0], 0.0)));
      o["sigma_u_m"] = num(std::sqrt(std::max(p[2][2], 0.0)));
      o["ellipse"] = {{"k_sigma", config_.ellipse_sigma},
                      {"major_m", num(el.major_m)},
                      {"minor_m", num(el.minor_m)},
                      {"angle_rad", num(el.angle_rad)}};
      o["resets"] = s.last.resets;
      o["recentred"] = s.last.recentred;
      o["last_reset_s"] = seconds(s.last_reset_t_ns);
    }
    est.push_back(o);
  }
  json aids = json::array();
  for (const auto& [inst, m] : aids_)
    for (const auto& [src, a] : m)
      aids.push_back({{"instance", inst},
                      {"source", src},
                      {"nis", num(a.nis)},
                      {"dof", a.dof},
                      {"gate", a.gate > 0 ? num(a.gate) : json(nullptr)},
                      {"accepted", a.accepted},
                      {"t_s", seconds(a.t_ns)},
                      {"accepted_seen", a.accepted_n},
                      {"rejected_seen", a.rejected_n},
                      {"detail", a.detail}});
  json filters = json::array();
  for (const auto& [inst, h] : filter_health_)
    filters.push_back({{"instance", inst},
                       {"status", h.status},
                       {"detail", h.detail},
                       {"accepted", h.accepted_total},
                       {"rejected", h.rejected_total},
                       {"t_s", seconds(h.t_ns)}});
  json health = json::array();
  for (const auto& [inst, h] : health_) {
    json counters = json::object();
    for (const auto& [k, v] : h.counters)
      counters[k] = v;
    health.push_back({{"instance", inst},
                      {"type", h.type},
                      {"status", h.status},
                      {"message", h.message},
                      {"counters", counters}});
  }
  json warns = json::array();
  for (const auto& w : warnings_)
    warns.push_back(
        {{"seq", w.seq}, {"t_s", seconds(w.t_ns)}, {"source", w.source}, {"text", w.text}});
  json truth = nullptr;
  if (!truth_.empty() && data_time_ns_ != INT64_MIN) {
    auto it = std::upper_bound(truth_.begin(), truth_.end(), data_time_ns_,
                               [](int64_t t, const TrackPoint& p) { return t < p.t_ns; });
    if (it != truth_.begin()) {
      --it;
      truth = {{"t_s", it->t_ns * 1e-9}, {"e_m", it->e_m}, {"n_m", it->n_m}};
    }
  }
  json origin = nullptr;
  if (has_origin_)
    origin = {{"lat_deg", origin_.lat_rad * 180.0 / M_PI},
              {"lon_deg", origin_.lon_rad * 180.0 / M_PI},
              {"alt_m", origin_.h_m}};
  json j = {{"data_time_s", seconds(data_time_ns_)},
            {"origin", origin},
            {"estimators", est},
            {"truth", truth},
            {"aiding", aids},
            {"filters", filters},
            {"health", health},
            {"warnings", warns}};
  j["server"] = json::parse(server_json, nullptr, false);
  if (j["server"].is_discarded()) j["server"] = nullptr;
  return dump(j);
}

std::string Dashboard::tracksJson() const {
  json paths = json::object();
  auto flat = [](const std::vector<TrackPoint>& pts) {
    json a = json::array();
    for (const auto& p : pts)
      a.push_back({std::round(p.e_m * 100) / 100, std::round(p.n_m * 100) / 100});
    return a;
  };
  for (const auto& [name, s] : estimators_)
    paths[name] = flat(s.track.points());
  json truth = json::array();
  if (!truth_.empty() && data_time_ns_ != INT64_MIN) {
    std::vector<TrackPoint> upto;
    for (const auto& p : truth_) {
      if (p.t_ns > data_time_ns_) break;
      upto.push_back(p);
    }
    const std::size_t step = std::max<std::size_t>(1, upto.size() / config_.history_points + 1);
    std::vector<TrackPoint> kept;
    for (std::size_t i = 0; i < upto.size(); i += step)
      kept.push_back(upto[i]);
    if (!upto.empty() && (kept.empty() || kept.back().t_ns != upto.back().t_ns))
      kept.push_back(upto.back());
    truth = flat(kept);
  }
  return dump({{"data_time_s", seconds(data_time_ns_)}, {"paths", paths}, {"truth", truth}});
}

std::string Dashboard::stateSchema() {
  return R"json({"$schema":"https://json-schema.org/draft/2020-12/schema","title":"fusion live dashboard state","type":"object","properties":{"data_time_s":{"type":["number","null"],"description":"newest sensor sample time, s on the vehicle's time base"},"origin":{"type":["object","null"],"description":"local ENU frame origin (WGS-84)"},"estimators":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"state":{"type":"string"},"fusion":{"type":"string"},"t_s":{"type":"number"},"lag_s":{"type":["number","null"]},"e_m":{"type":"number"},"n_m":{"type":"number"},"u_m":{"type":"number"},"sigma_e_m":{"type":"number"},"sigma_n_m":{"type":"number"},"ellipse":{"type":"object"},"resets":{"type":"integer"},"recentred":{"type":"integer"}}}},"truth":{"type":["object","null"]},"aiding":{"type":"array"},"filters":{"type":"array"},"health":{"type":"array"},"warnings":{"type":"array"},"server":{"type":["object","null"]}}})json";
}

std::string Dashboard::tracksSchema() {
  return R"json({"$schema":"https://json-schema.org/draft/2020-12/schema","title":"fusion live dashboard paths","type":"object","properties":{"data_time_s":{"type":["number","null"]},"paths":{"type":"object","description":"estimator -> [[east_m, north_m], ...], oldest first, decimated","additionalProperties":{"type":"array","items":{"type":"array","items":{"type":"number"}}}},"truth":{"type":"array","items":{"type":"array","items":{"type":"number"}}}}})json";
}

}  // namespace fusion::live
