// The launch file's header sections: vehicle, domain, log_level, transport, security, qos.
#include "launch_detail.hpp"

#include <filesystem>

#include "fusion/runtime/domain.hpp"
#include "fusion/runtime/security.hpp"

namespace fusion::runtime::launch_detail {

void parseTransport(Ctx& c, const YAML::Node& n, const std::string& path, TransportConfig& t) {
  if (!c.map(n, path, {"shared_memory", "interfaces", "initial_peers", "discovery_server"})) return;
  if (n["shared_memory"])
    if (auto b = c.boolean(n["shared_memory"], path + ".shared_memory")) t.shared_memory = *b;
  for (const char* key : {"interfaces", "initial_peers"}) {
    if (!n[key]) continue;
    auto list = c.strings(n[key], path + "." + key);
    if (!list) continue;
    for (std::size_t i = 0; i < list->size(); ++i)
      if (!isIPv4((*list)[i]))
        c.add(n[key][i], path + "." + key + "[" + std::to_string(i) + "]",
              "must be an IPv4 address", show(n[key][i]));
    if (std::string(key) == "interfaces") {
      if (list->empty())
        c.add(n[key], path + ".interfaces", "must name at least one address", "[]");
      t.interfaces = *list;
    } else {
      t.initial_peers = *list;
    }
  }
  if (n["discovery_server"]) {
    if (auto s = c.string(n["discovery_server"], path + ".discovery_server")) {
      const auto colon = s->rfind(':');
      bool ok = s->empty();
      if (!ok && colon != std::string::npos && isIPv4(s->substr(0, colon))) {
        try {
          const int port = std::stoi(s->substr(colon + 1));
          ok = port > 0 && port <= 65535;
        } catch (const std::exception&) {
        }
      }
      if (!ok)
        c.add(n["discovery_server"], path + ".discovery_server", "must be ip:port",
              show(n["discovery_server"]));
      else
        t.discovery_server = *s;
    }
  }
}

std::optional<Protection> parseProtection(Ctx& c, const YAML::Node& n, const std::string& path) {
  auto s = c.string(n, path);
  if (!s) return std::nullopt;
  if (*s == "none") return Protection::kNone;
  if (*s == "sign") return Protection::kSign;
  if (*s == "encrypt") return Protection::kEncrypt;
  c.add(n, path, "must be one of: none, sign, encrypt", show(n));
  return std::nullopt;
}

void parseSecurity(Ctx& c, const YAML::Node& n, SecurityConfig& sec) {
  if (!c.map(n, "security", {"directory", "protection", "discovery", "rtps"})) return;
  if (!n["directory"]) {
    c.add(n, "security.directory",
          "required key missing (the folder `fusion security init FILE --out DIR` made)", "");
  } else if (auto d = c.string(n["directory"], "security.directory")) {
    if (d->empty() || d->find('\0') != std::string::npos) {
      c.add(n["directory"], "security.directory", "must be a folder path", show(n["directory"]));
    } else {
      std::filesystem::path dp(*d);
      if (dp.is_relative()) dp = std::filesystem::path(c.base_dir) / dp;
      sec.directory = dp.lexically_normal().string();
      sec.enabled = true;
      sec.line = n["directory"].Mark().line + 1;
      sec.column = n["directory"].Mark().column + 1;
    }
  }
  if (n["protection"] &&
      c.map(n["protection"], "security.protection", {"sensor", "estimate", "command", "health"})) {
    for (const auto& [key, role] :
         std::vector<std::pair<std::string, QosRole>>{{"sensor", QosRole::kSensor},
                                                      {"estimate", QosRole::kEstimate},
                                                      {"command", QosRole::kCommand},
                                                      {"health", QosRole::kHealth}})
      if (n["protection"][key])
        if (auto p = parseProtection(c, n["protection"][key], "security.protection." + key))
          sec.protection[role] = *p;
  }
  if (n["discovery"])
    if (auto p = parseProtection(c, n["discovery"], "security.discovery")) sec.discovery = *p;
  if (n["rtps"])
    if (auto p = parseProtection(c, n["rtps"], "security.rtps")) sec.rtps = *p;
}

QosOverride parseQos(Ctx& c, const YAML::Node& n, const std::string& path) {
  QosOverride q;
  q.node = n;
  q.path = path;
  if (!c.map(n, path,
             {"reliability", "durability", "history_depth", "deadline_ms", "liveliness_lease_ms"}))
    return q;
  // A key that must name one of two values.
  auto either = [&](const char* key, const char* first,
                    const char* second) -> std::optional<std::string> {
    if (!n[key]) return std::nullopt;
    const std::string p = path + "." + key;
    auto s = c.string(n[key], p);
    if (s && *s != first && *s != second) {
      c.add(n[key], p, std::string("must be ") + first + " or " + second, show(n[key]));
      return std::nullopt;
    }
    return s;
  };
  if (auto v = either("reliability", "reliable", "best_effort")) q.reliable = *v == "reliable";
  if (auto v = either("durability", "volatile", "transient_local"))
    q.transient_local = *v == "transient_local";
  if (n["history_depth"])
    if (auto v = c.integer(n["history_depth"], path + ".history_depth"))
      if (c.inRange(n["history_depth"], path + ".history_depth", static_cast<double>(*v), 1, 100000,
                    ""))
        q.depth = static_cast<int>(*v);
  for (const char* key : {"deadline_ms", "liveliness_lease_ms"}) {
    if (!n[key]) continue;
    if (auto v = c.number(n[key], path + "." + key))
      if (c.inRange(n[key], path + "." + key, *v, 0.0, 3.6e6, "ms")) {
        const auto ns = static_cast<int64_t>(std::llround(*v * 1e6));
        (std::string(key) == "deadline_ms" ? q.deadline_ns : q.lease_ns) = ns;
      }
  }
  return q;
}

std::map<std::string, QosOverride> parseHeader(Ctx& c, YAML::Node& root, LaunchConfig& cfg) {
  // vehicle
  if (!root["vehicle"]) {
    c.add(root, "vehicle", "required key missing", "");
  } else if (auto v = c.string(root["vehicle"], "vehicle")) {
    if (!isIdentifier(*v))
      c.add(root["vehicle"], "vehicle", kIdentifierRule, show(root["vehicle"]));
    cfg.vehicle = *v;
  }
  if (root["domain"])
    if (auto d = c.integer(root["domain"], "domain"))
      if (c.inRange(root["domain"], "domain", static_cast<double>(*d), 0, kMaxDomainId, ""))
        cfg.domain = static_cast<int>(*d);
  if (root["log_level"])
    if (auto s = c.string(root["log_level"], "log_level")) {
      if (*s == "debug" || *s == "info" || *s == "warn" || *s == "error")
        cfg.log_level = *s;
      else
        c.add(root["log_level"], "log_level", "must be one of: debug, info, warn, error",
              show(root["log_level"]));
    }
  if (root["transport"]) parseTransport(c, root["transport"], "transport", cfg.transport);
  if (root["security"]) parseSecurity(c, root["security"], cfg.security);

  std::map<std::string, QosOverride> qos_overrides;  // by resolved topic
  if (root["qos"] && c.anyMap(root["qos"], "qos")) {
    for (const auto& kv : root["qos"]) {
      const std::string topic = kv.first.Scalar();
      const std::string path = "qos." + topic;
      if (!isTopicName(topic)) {
        c.add(kv.first, "qos", "must be a topic name (at most 200 characters)", quoted(topic));
        continue;
      }
      qos_overrides[resolveTopic(topic, cfg.vehicle, "")] = parseQos(c, kv.second, path);
    }
  }
  return qos_overrides;
}

}  // namespace fusion::runtime::launch_detail
