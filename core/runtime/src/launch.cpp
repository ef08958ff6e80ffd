#include "fusion/runtime/launch.hpp"

#include "fusion/runtime/domain.hpp"
#include "fusion/runtime/security.hpp"
#include "fusion/runtime/wire_types.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace fusion::runtime {

std::string ConfigIssue::str() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line << ':' << column;
  os << ": " << (path.empty() ? "(document)" : path) << ": " << rule;
  // A 50,000-character value is shown by its start and its length, not whole.
  constexpr std::size_t kShown = 120;
  if (value.size() > kShown)
    os << " (got " << value.substr(0, kShown) << "... " << value.size() << " characters)";
  else if (!value.empty())
    os << " (got " << value << ")";
  return os.str();
}

// At most this many problems are printed (all are kept in issues()): a file with 200,000 of
// them is a wrong file, and printing them all took longer than reading it.
static constexpr std::size_t kIssuesPrinted = 100;

static std::string joinIssues(const std::vector<ConfigIssue>& issues) {
  std::ostringstream os;
  os << issues.size() << (issues.size() == 1 ? " problem" : " problems")
     << " in the launch configuration:";
  for (std::size_t k = 0; k < issues.size() && k < kIssuesPrinted; ++k)
    os << "\n  " << issues[k].str();
  if (issues.size() > kIssuesPrinted)
    os << "\n  ... and " << issues.size() - kIssuesPrinted << " more (the first " << kIssuesPrinted
       << " are shown; fix those and check again)";
  return os.str();
}

LaunchError::LaunchError(std::vector<ConfigIssue> issues)
    : std::runtime_error(joinIssues(issues)), issues_(std::move(issues)) {}

const TopicBinding* ComponentConfig::topic(const std::string& role) const {
  for (const auto& t : topics)
    if (t.role == role) return &t;
  return nullptr;
}

const NodeConfig* LaunchConfig::node(const std::string& name) const {
  for (const auto& n : nodes)
    if (n.name == name) return &n;
  return nullptr;
}

namespace {
std::string withInstance(std::string n, const std::string& instance) {
  for (auto pos = n.find("{instance}"); pos != std::string::npos;
       pos = n.find("{instance}", pos + instance.size()))
    n.replace(pos, 10, instance);
  return n;
}
}  // namespace

std::string resolveTopic(const std::string& name, const std::string& vehicle,
                         const std::string& instance) {
  const std::string n = withInstance(name, instance);
  if (!n.empty() && n[0] == '/') return n.substr(1);
  return vehicle + "/" + n;
}

std::string resolveRos2Topic(const std::string& name, const std::string& vehicle,
                             const std::string& instance) {
  const std::string n = withInstance(name, instance);
  if (!n.empty() && n[0] == '/') return "rt" + n;
  return "rt/" + vehicle + "/" + n;
}

std::string topicPattern(const std::string& type_name, const std::string& default_topic) {
  return isRos2Type(type_name) ? resolveRos2Topic(default_topic, "<vehicle>", "{instance}")
                               : resolveTopic(default_topic, "<vehicle>", "{instance}");
}

QosSettings ros2Qos(Direction direction) {
  QosSettings q;
  q.transient_local = false;
  if (direction == Direction::kPublish) {
    q.reliable = true;
    q.history_depth = 10;
  } else {
    q.reliable = false;
    q.history_depth = 100;
  }
  return q;
}

bool usesRos2(const LaunchConfig& cfg) {
  for (const auto& [name, cc] : cfg.components)
    for (const auto& b : cc.topics)
      if (isRos2Type(b.type_name)) return true;
  return false;
}

namespace {

// Names are checked by hand, not with std::regex: libstdc++'s regex recurses per character and a
// 50,000-character vehicle name overflowed the stack (SIGSEGV in `fusion check`).
constexpr std::size_t kMaxIdentifier = 64, kMaxTopic = 200;
const char* const kIdentifierRule = "must match [a-z][a-z0-9_]* (at most 64 characters)";

bool isIdentifier(const std::string& s) {
  if (s.empty() || s.size() > kMaxIdentifier || s[0] < 'a' || s[0] > 'z') return false;
  for (char ch : s)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_')) return false;
  return true;
}

// /?seg(/seg)*, seg = [A-Za-z0-9_{}]+, at most kMaxTopic characters.
bool isTopicName(const std::string& s) {
  if (s.empty() || s.size() > kMaxTopic) return false;
  std::size_t i = s[0] == '/' ? 1 : 0;
  bool seg = false;
  for (; i < s.size(); ++i) {
    const char ch = s[i];
    if (ch == '/') {
      if (!seg) return false;
      seg = false;
    } else if ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
               ch == '_' || ch == '{' || ch == '}') {
      seg = true;
    } else {
      return false;
    }
  }
  return seg;
}

// A value as a message shows it: quoted, long ones cut (a message must stay readable).
std::string quoted(const std::string& v) {
  if (v.size() <= 80) return "'" + v + "'";
  return "'" + v.substr(0, 60) + "...' (" + std::to_string(v.size()) + " characters)";
}

// The first cycle in the graph of data topics (publisher -> subscriber, by the types' declared
// topics), as (component, topic it publishes to the next) pairs; empty if none. By-name
// subscriptions are left out: a local's read of its master's state to rejoin, a master's of its
// locals, a recorder's, none of them a stream that waits on its reader.
std::vector<std::pair<std::string, std::string>> dataTopicCycle(const LaunchConfig& cfg) {
  std::map<std::string, std::vector<std::string>> readers;  // topic -> subscribing components
  for (const auto& [inst, cc] : cfg.components) {
    for (const auto& b : cc.topics)
      if (b.direction == Direction::kSubscribe && b.type_name != WireTraits<msg::Heartbeat>::name &&
          b.type_name != WireTraits<msg::FusionCommand>::name)
        readers[b.topic].push_back(inst);
  }
  // component -> (topic, next component)
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> next;
  for (const auto& [inst, cc] : cfg.components)
    for (const auto& b : cc.topics)
      if (b.direction == Direction::kPublish && b.type_name != WireTraits<msg::Heartbeat>::name &&
          b.type_name != WireTraits<msg::FusionCommand>::name)
        for (const auto& r : readers[b.topic])
          next[inst].push_back({b.topic, r});
  std::map<std::string, int> state;  // 0 unseen, 1 on the path, 2 done
  std::vector<std::pair<std::string, std::string>> path;
  std::vector<std::pair<std::string, std::string>> found;
  std::function<bool(const std::string&)> visit = [&](const std::string& u) {
    state[u] = 1;
    for (const auto& edge : next[u]) {
      const std::string& topic = edge.first;
      const std::string& v = edge.second;
      path.push_back({u, topic});
      if (state[v] == 1) {
        auto it =
            std::find_if(path.begin(), path.end(), [&](const auto& e) { return e.first == v; });
        found.assign(it, path.end());
        return true;
      }
      if (state[v] == 0 && visit(v)) return true;
      path.pop_back();
    }
    state[u] = 2;
    return false;
  };
  for (const auto& [inst, cc] : cfg.components)
    if (state[inst] == 0 && visit(inst)) return found;
  return {};
}

std::string describeCycle(const std::vector<std::pair<std::string, std::string>>& cycle) {
  std::string s;
  for (const auto& [who, topic] : cycle)
    s += who + " -> (" + topic + ") -> ";
  return s + cycle.front().first;
}

// A path the filesystem cannot take (PATH_MAX 4096, NAME_MAX 255 on Linux), said with the rule
// instead of a filesystem_error later.
std::string pathLengthProblem(const std::string& p) {
  if (p.size() > 4095) return "path longer than 4095 characters (" + std::to_string(p.size()) + ")";
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find('/', start), p.size());
    if (end - start > 255)
      return "a name in the path is longer than 255 characters (" + std::to_string(end - start) +
             ")";
    start = end + 1;
  }
  return "";
}

std::string show(const YAML::Node& n) {
  if (!n.IsDefined()) return "";
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      return quoted(n.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "";
  }
}

std::string joinKeys(const std::vector<std::string>& keys) {
  std::string s;
  for (const auto& k : keys)
    s += (s.empty() ? "" : ", ") + k;
  return s;
}

struct Ctx {
  std::string file;
  std::string base_dir;  // relative path parameters are relative to this (the file's folder)
  std::vector<std::string> overridden;  // key paths set with --set
  std::vector<ConfigIssue> issues;

  void add(const YAML::Node& n, const std::string& path, const std::string& rule,
           const std::string& value) {
    ConfigIssue i;
    i.path = path;
    i.rule = rule;
    i.value = value;
    for (const auto& o : overridden)
      if (path == o || path.rfind(o + ".", 0) == 0) {
        i.file = "--set " + o;
        issues.push_back(i);
        return;
      }
    i.file = file;
    if (n.IsDefined() && n.Mark().pos >= 0) {
      i.line = n.Mark().line + 1;
      i.column = n.Mark().column + 1;
    }
    issues.push_back(i);
  }

  // A mapping whose keys must all be known. Returns false (reported) when not a mapping.
  bool map(const YAML::Node& n, const std::string& path, const std::vector<std::string>& allowed) {
    if (!n.IsMap()) {
      add(n, path, "must be a mapping", show(n));
      return false;
    }
    for (const auto& kv : n) {
      const std::string key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        add(kv.first, path.empty() ? key : path + "." + key,
            "unknown key (allowed: " + joinKeys(allowed) + ")", "");
    }
    return true;
  }

  // A mapping with free keys (instance names, topic names, roles).
  bool anyMap(const YAML::Node& n, const std::string& path) {
    if (n.IsMap()) return true;
    add(n, path, "must be a mapping", show(n));
    return false;
  }

  std::optional<std::string> string(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar()) {
      add(n, path, "must be a string", show(n));
      return std::nullopt;
    }
    return n.Scalar();
  }
  std::optional<bool> boolean(const YAML::Node& n, const std::string& path) {
    bool b = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b)) {
      add(n, path, "must be true or false", show(n));
      return std::nullopt;
    }
    return b;
  }
  std::optional<int64_t> integer(const YAML::Node& n, const std::string& path) {
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
      add(n, path, "must be an integer", show(n));
      return std::nullopt;
    }
    return static_cast<int64_t>(v);
  }
  std::optional<double> number(const YAML::Node& n, const std::string& path) {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) {
      add(n, path, "must be a number", show(n));
      return std::nullopt;
    }
    if (!std::isfinite(v)) {
      add(n, path, "must be a finite number", show(n));
      return std::nullopt;
    }
    return v;
  }
  bool inRange(const YAML::Node& n, const std::string& path, double v, std::optional<double> lo,
               std::optional<double> hi, const std::string& unit) {
    std::ostringstream rule;
    rule.precision(12);
    const std::string u = unit.empty() ? "" : " " + unit;
    if (lo && v < *lo) {
      rule << "must be >= " << *lo << u;
      if (hi) rule << " and <= " << *hi << u;
      add(n, path, rule.str(), show(n));
      return false;
    }
    if (hi && v > *hi) {
      rule << "must be <= " << *hi << u;
      if (lo) rule << " and >= " << *lo << u;
      add(n, path, rule.str(), show(n));
      return false;
    }
    return true;
  }
  std::optional<std::vector<std::string>> strings(const YAML::Node& n, const std::string& path) {
    if (!n.IsSequence()) {
      add(n, path, "must be a list of strings", show(n));
      return std::nullopt;
    }
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      auto s = string(n[i], path + "[" + std::to_string(i) + "]");
      if (s) out.push_back(*s);
    }
    return out;
  }
};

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

struct QosOverride {
  YAML::Node node;
  std::string path;
  std::optional<bool> reliable, transient_local;
  std::optional<int> depth;
  std::optional<int64_t> deadline_ns, lease_ns;
  bool used = false;
  void apply(QosSettings& q) const {
    if (reliable) q.reliable = *reliable;
    if (transient_local) q.transient_local = *transient_local;
    if (depth) q.history_depth = *depth;
    if (deadline_ns) q.deadline_ns = *deadline_ns;
    if (lease_ns) q.liveliness_lease_ns = *lease_ns;
  }
};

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

std::optional<ParamValue> parseParam(Ctx& c, const YAML::Node& n, const std::string& path,
                                     const ParamSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool:
      if (auto b = c.boolean(n, path)) return ParamValue(*b);
      return std::nullopt;
    case ParamType::kInt: {
      auto v = c.integer(n, path);
      if (!v || !c.inRange(n, path, static_cast<double>(*v), spec.min, spec.max, spec.unit))
        return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kDouble: {
      auto v = c.number(n, path);
      if (!v || !c.inRange(n, path, *v, spec.min, spec.max, spec.unit)) return std::nullopt;
      return ParamValue(*v);
    }
    case ParamType::kStringMap: {
      if (!n.IsMap()) {
        c.add(n, path, "must be a mapping of names to strings", show(n));
        return std::nullopt;
      }
      StringMap out;
      bool ok = true;
      for (const auto& kv : n) {
        const std::string key = kv.first.Scalar();
        if (!spec.choices.empty() &&
            std::find(spec.choices.begin(), spec.choices.end(), key) == spec.choices.end()) {
          c.add(kv.first, path + "." + key, "unknown key (known: " + joinKeys(spec.choices) + ")",
                key);
          ok = false;
          continue;
        }
        auto v = c.string(kv.second, path + "." + key);
        if (!v) {
          ok = false;
          continue;
        }
        out[key] = *v;
      }
      if (!ok) return std::nullopt;
      return ParamValue(out);
    }
    case ParamType::kString: {
      auto s = c.string(n, path);
      if (!s) return std::nullopt;
      if (spec.path != ParamSpec::Path::kNone && !s->empty()) {
        if (const std::string why = pathLengthProblem(*s); !why.empty()) {
          c.add(n, path, why, show(n));
          return std::nullopt;
        }
        std::filesystem::path fp(*s);
        if (fp.is_relative()) fp = std::filesystem::path(c.base_dir) / fp;
        fp = fp.lexically_normal();
        if (spec.path == ParamSpec::Path::kInput) {
          // Never an exception (a filesystem_error without a location): every failure is said here.
          std::error_code ec;
          const auto st = std::filesystem::status(fp, ec);
          if (st.type() == std::filesystem::file_type::not_found) {
            c.add(n, path, "file or folder not found: " + fp.string(), show(n));
            return std::nullopt;
          }
          if (ec) {
            c.add(n, path, "cannot be read: " + ec.message() + " (" + fp.string() + ")", show(n));
            return std::nullopt;
          }
          // A device (/dev/zero), a FIFO or a socket never ends, or blocks: not a log.
          if (!std::filesystem::is_regular_file(st) && !std::filesystem::is_directory(st)) {
            c.add(n, path,
                  "is not a regular file or folder (a device, FIFO or socket would never end or "
                  "would block): " +
                      fp.string(),
                  show(n));
            return std::nullopt;
          }
        }
        if (spec.validator) {
          const std::string why = spec.validator(fp.string());
          if (!why.empty()) {
            c.add(n, path, why, show(n));
            return std::nullopt;
          }
        }
        return ParamValue(fp.string());
      }
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), *s) == spec.choices.end()) {
        c.add(n, path, "must be one of: " + joinKeys(spec.choices), show(n));
        return std::nullopt;
      }
      return ParamValue(*s);
    }
    case ParamType::kDoubleList: {
      if (!n.IsSequence()) {
        c.add(n, path, "must be a list of numbers", show(n));
        return std::nullopt;
      }
      if (spec.list_size >= 0 && static_cast<int>(n.size()) != spec.list_size) {
        c.add(n, path, "must have " + std::to_string(spec.list_size) + " elements",
              std::to_string(n.size()) + " elements");
        return std::nullopt;
      }
      std::vector<double> out;
      bool ok = true;
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        auto v = c.number(n[i], p);
        if (!v || !c.inRange(n[i], p, *v, spec.min, spec.max, spec.unit)) {
          ok = false;
          continue;
        }
        out.push_back(*v);
      }
      if (!ok) return std::nullopt;
      return ParamValue(out);
    }
  }
  return std::nullopt;
}

void applyOverride(Ctx& c, YAML::Node& root, const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    c.issues.push_back({"--set", 0, 0, arg, "must be key.path=value", arg});
    return;
  }
  const std::string path = arg.substr(0, eq), value = arg.substr(eq + 1);
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) {
      c.issues.push_back({"--set", 0, 0, path, "key path has an empty part", arg});
      return;
    }
    keys.push_back(k);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    c.issues.push_back(
        {"--set", 0, 0, path, std::string("value is not valid YAML: ") + e.msg, value});
    return;
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = cur[keys[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[keys[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[keys[i]];
    } else if (!next.IsMap()) {
      c.issues.push_back({"--set", 0, 0, path,
                          "'" + keys[i] + "' is not a mapping, cannot set a key below it", arg});
      return;
    }
    YAML::Node tmp;
    tmp.reset(next);
    cur.reset(tmp);
  }
  cur[keys.back()] = parsed;
  c.overridden.push_back(path);
}

const std::vector<std::string> kRootKeys = {"vehicle",  "domain", "log_level",  "transport",
                                            "security", "qos",    "components", "nodes"};

// Problems YAML itself lets through, which would change a launch file's meaning silently:
// a key given twice in one mapping (yaml-cpp keeps the first for a lookup, so a later value would
// be ignored), an explicit tag (`!custom`: no launch value has one), and (parseLaunchYaml) a
// second document.
void strictYaml(const YAML::Node& n, const std::string& file, std::vector<ConfigIssue>& out) {
  if (out.size() >= 100) return;
  const std::string& tag = n.Tag();
  if (!tag.empty() && tag != "?" && tag != "!" && tag.rfind("tag:yaml.org,2002:", 0) != 0)
    out.push_back({file, n.Mark().line + 1, n.Mark().column + 1, "",
                   "a YAML tag is not part of a launch file", tag});
  if (n.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : n) {
      const YAML::Node& k = kv.first;
      if (k.IsScalar()) {
        const auto [it, fresh] = seen.emplace(k.Scalar(), k.Mark().line + 1);
        if (!fresh)
          out.push_back({file, k.Mark().line + 1, k.Mark().column + 1, "",
                         "duplicate key (first at line " + std::to_string(it->second) +
                             "): one of them would be ignored",
                         quoted(k.Scalar())});
      }
      strictYaml(kv.second, file, out);
    }
  } else if (n.IsSequence()) {
    for (const auto& e : n)
      strictYaml(e, file, out);
  }
}

// Where the second document of a YAML stream begins, if there is one. yaml-cpp 0.7's LoadAll
// loops for ever, allocating, on some malformed input (a lone ",": jbeder/yaml-cpp#1040, fixed
// upstream in 0.8.1 by #1319): the documents are counted here with a parser that is stopped
// after the second one, and only the first is built.
struct DocumentCounter : YAML::EventHandler {
  int documents = 0;
  YAML::Mark second;
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 2) second = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The size of the first document with its aliases expanded, and its depth (checkYamlSize).
struct ExpansionCounter : YAML::EventHandler {
  static constexpr uint64_t kMaxNodes = 1'000'000;
  static constexpr std::size_t kMaxDepth = 64;
  int documents = 0;
  std::vector<uint64_t> open;  // the nodes counted so far in each open collection
  std::vector<YAML::anchor_t> anchors;
  std::map<YAML::anchor_t, uint64_t> sizes;
  uint64_t total = 0;
  std::optional<YAML::Mark> too_big, too_deep;
  void count(uint64_t n, const YAML::Mark& m) {
    uint64_t& to = open.empty() ? total : open.back();
    to = std::min(to + n, kMaxNodes + 1);
    if (to > kMaxNodes && !too_big) too_big = m;
  }
  void OnDocumentStart(const YAML::Mark&) override { ++documents; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { leaf(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    const auto it = sizes.find(a);
    count(it == sizes.end() ? 1 : it->second, m);
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                const std::string&) override {
    leaf(m, a);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    start(m, a);
  }
  void OnSequenceEnd() override { end(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    start(m, a);
  }
  void OnMapEnd() override { end(); }
  void leaf(const YAML::Mark& m, YAML::anchor_t a) {
    if (a) sizes[a] = 1;
    count(1, m);
  }
  void start(const YAML::Mark& m, YAML::anchor_t a) {
    open.push_back(1);
    anchors.push_back(a);
    if (open.size() > kMaxDepth && !too_deep) too_deep = m;
    last = m;
  }
  void end() {
    const uint64_t n = open.back();
    const YAML::anchor_t a = anchors.back();
    open.pop_back();
    anchors.pop_back();
    if (a) sizes[a] = n;
    count(n, last);
  }
  YAML::Mark last;
};

}  // namespace

void checkYamlSize(const std::string& yaml, const std::string& name) {
  ExpansionCounter counter;
  try {
    std::istringstream in(yaml);
    YAML::Parser parser(in);
    parser.HandleNextDocument(counter);
  } catch (const YAML::ParserException& e) {
    throw LaunchError(
        {{name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg, ""}});
  }
  if (counter.too_deep)
    throw LaunchError({{name, counter.too_deep->line + 1, counter.too_deep->column + 1, "",
                        "nested deeper than 64 levels: not a launch file or scenario", ""}});
  if (counter.too_big)
    throw LaunchError({{name, counter.too_big->line + 1, counter.too_big->column + 1, "",
                        "more than 1,000,000 YAML nodes once its aliases are expanded (nested "
                        "aliases: an alias bomb?)",
                        ""}});
}

namespace {

// One YAML document from a file or a string, refused as a LaunchError when YAML alone would
// accept what the launch file cannot mean.
YAML::Node parseLaunchYaml(const std::string& text, const std::string& name, bool is_file) {
  std::string content;
  YAML::Node doc;
  DocumentCounter counter;
  try {
    if (is_file) {
      std::error_code ec;
      const auto st = std::filesystem::status(text, ec);
      if (ec || !std::filesystem::exists(st))
        throw LaunchError({{name, 0, 0, "", "cannot read the file", ""}});
      if (!std::filesystem::is_regular_file(st))
        throw LaunchError({{name, 0, 0, "", "is not a regular file (a directory?)", ""}});
      constexpr std::uintmax_t kMaxBytes = 16u << 20;
      if (std::filesystem::file_size(text, ec) > kMaxBytes)
        throw LaunchError({{name, 0, 0, "", "larger than 16 MiB: not a launch file",
                            std::to_string(std::filesystem::file_size(text, ec)) + " bytes"}});
      std::ifstream in(text, std::ios::binary);
      if (!in) throw LaunchError({{name, 0, 0, "", "cannot read the file", ""}});
      std::ostringstream ss;
      ss << in.rdbuf();
      content = ss.str();
    }
    const std::string& yaml = is_file ? content : text;
    checkYamlSize(yaml, name);
    {
      std::istringstream in(yaml);
      YAML::Parser parser(in);
      for (int k = 0; k < 2 && parser.HandleNextDocument(counter); ++k) {
      }
    }
    if (counter.documents > 0) doc = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw LaunchError(
        {{name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg, ""}});
  }
  std::vector<ConfigIssue> issues;
  if (counter.documents > 1)
    issues.push_back({name, counter.second.line + 1, counter.second.column + 1, "",
                      "a second YAML document: a launch file has one (it would be ignored)", ""});
  if (counter.documents == 0) return YAML::Node();
  strictYaml(doc, name, issues);
  if (!issues.empty()) throw LaunchError(issues);
  return doc;
}

LaunchConfig load(const std::string& text, const std::string& name,
                  const std::vector<std::string>& sets, bool is_file) {
  Ctx c;
  c.file = name;
  c.base_dir = is_file
                   ? std::filesystem::absolute(std::filesystem::path(text)).parent_path().string()
                   : std::filesystem::current_path().string();
  LaunchConfig cfg;
  cfg.file = name;
  cfg.overrides = sets;
  YAML::Node root = parseLaunchYaml(text, name, is_file);
  for (const auto& s : sets)
    applyOverride(c, root, s);
  if (!c.map(root, "", kRootKeys)) throw LaunchError(c.issues);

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

  // components
  const auto& registry = ComponentRegistry::instance();
  if (!root["components"]) {
    c.add(root, "components", "required key missing", "");
  } else if (c.anyMap(root["components"], "components")) {
    if (root["components"].size() == 0)
      c.add(root["components"], "components", "must list at least one component", "");
    for (const auto& kv : root["components"]) {
      const std::string inst = kv.first.Scalar();
      const std::string path = "components." + inst;
      const YAML::Node n = kv.second;
      if (!isIdentifier(inst)) {  // not checked further: every message would carry the name
        c.add(kv.first, "components", std::string("instance name ") + kIdentifierRule,
              quoted(inst));
        continue;
      }
      if (!c.map(n, path, {"type", "parameters", "topics", "heartbeat_period_s", "queue_limit"}))
        continue;
      ComponentConfig cc;
      cc.name = inst;
      if (!n["type"]) {
        c.add(n, path + ".type", "required key missing", "");
        continue;
      }
      auto type = c.string(n["type"], path + ".type");
      if (!type) continue;
      const ComponentSpec* spec = registry.find(*type);
      if (!spec) {
        c.add(n["type"], path + ".type",
              registry.types().empty()
                  ? "unknown component type (this program has no component types linked in)"
                  : "unknown component type (known: " + joinKeys(registry.types()) + ")",
              show(n["type"]));
        continue;
      }
      cc.type = *type;
      // parameters
      std::map<std::string, ParamValue> values;
      for (const auto& p : spec->params) {
        if (!p.required) values[p.name] = p.default_value;
        cc.param_is_default[p.name] = true;
      }
      if (n["parameters"]) {
        const YAML::Node ps = n["parameters"];
        if (!ps.IsMap() && !ps.IsNull()) {
          c.add(ps, path + ".parameters", "must be a mapping", show(ps));
        } else if (ps.IsMap()) {
          for (const auto& pkv : ps) {
            const std::string pname = pkv.first.Scalar();
            const std::string ppath = path + ".parameters." + pname;
            const ParamSpec* p = spec->findParam(pname);
            if (!p && spec->removed.count(pname)) {
              c.add(pkv.first, ppath, "removed: " + spec->removed.at(pname), "");
              continue;
            }
            if (!p) {
              std::vector<std::string> names;
              for (const auto& q : spec->params)
                names.push_back(q.name);
              c.add(pkv.first, ppath,
                    "unknown parameter of " + cc.type + " (known: " + joinKeys(names) + ")", "");
              continue;
            }
            if (auto v = parseParam(c, pkv.second, ppath, *p)) {
              values[pname] = *v;
              cc.param_is_default[pname] = false;
            }
          }
        }
      }
      // Parameter files (a calibration file): their keys as if set here, checked the same way.
      for (const auto& p : spec->params) {
        if (!p.merges_parameters || cc.param_is_default[p.name]) continue;
        const auto* file = std::get_if<std::string>(&values[p.name]);
        if (!file || file->empty()) continue;
        YAML::Node doc;
        try {
          doc = parseLaunchYaml(*file, *file, true);
        } catch (const LaunchError& e) {
          for (const auto& i : e.issues())
            c.issues.push_back(i);
          continue;
        } catch (const std::exception& e) {
          c.add(n["parameters"][p.name], path + ".parameters." + p.name,
                "cannot read the parameter file", e.what());
          continue;
        }
        const std::string saved = c.file;
        c.file = *file;
        if (!doc.IsMap()) {
          c.add(doc, p.name, "must be a mapping of " + cc.type + " parameters", show(doc));
        } else {
          for (const auto& fkv : doc) {
            const std::string key = fkv.first.Scalar();
            if (key == "report") continue;  // fusion calibrate's statistics
            const ParamSpec* q = spec->findParam(key);
            if (!q || q->merges_parameters) {
              c.add(fkv.first, key,
                    "not a parameter of " + cc.type +
                        " (the file is for another "
                        "sensor, or of another version?)",
                    "");
              continue;
            }
            if (!cc.param_is_default[key]) {
              c.add(fkv.first, key,
                    "also set in the launch file (" + path + ".parameters." + key +
                        "): set it in one place",
                    "");
              continue;
            }
            if (auto v = parseParam(c, fkv.second, key, *q)) {
              values[key] = *v;
              cc.param_is_default[key] = false;
            }
          }
        }
        c.file = saved;
      }
      for (const auto& p : spec->params)
        if (p.required && !values.count(p.name) &&
            !(n["parameters"] && n["parameters"].IsMap() && n["parameters"][p.name]))
          c.add(n, path + ".parameters." + p.name,
                "required parameter missing (" + p.description + ")", "");
      cc.params = Params(values);
      // topics
      std::map<std::string, std::string> remap;
      std::map<std::string, YAML::Node> remap_nodes;
      if (n["topics"] && c.anyMap(n["topics"], path + ".topics")) {
        for (const auto& tkv : n["topics"]) {
          const std::string role = tkv.first.Scalar();
          const std::string tpath = path + ".topics." + role;
          if (!spec->findTopic(role)) {
            std::vector<std::string> roles;
            for (const auto& t : spec->topics)
              roles.push_back(t.role);
            c.add(tkv.first, tpath,
                  "unknown topic role of " + cc.type + " (known: " + joinKeys(roles) + ")", "");
            continue;
          }
          auto t = c.string(tkv.second, tpath);
          if (!t) continue;
          if (!isTopicName(*t)) {
            c.add(tkv.second, tpath,
                  "must be a topic name (letters, digits, _ and /, at most 200 characters)",
                  show(tkv.second));
            continue;
          }
          remap[role] = *t;
          remap_nodes[role] = tkv.second;
        }
      }
      for (const auto& ts : spec->topics) {
        TopicBinding b;
        b.role = ts.role;
        b.type_name = ts.type_name;
        b.direction = ts.direction;
        const bool remapped = remap.count(ts.role) > 0;
        const std::string& topic_name = remapped ? remap[ts.role] : ts.default_topic;
        const bool ros2 = isRos2Type(ts.type_name);
        b.topic = ros2 ? resolveRos2Topic(topic_name, cfg.vehicle, inst)
                       : resolveTopic(topic_name, cfg.vehicle, inst);
        b.qos = ros2 ? ros2Qos(ts.direction) : defaultQos(ts.qos);
        b.topic_class = ts.qos;
        cc.topics.push_back(b);
      }
      if (n["heartbeat_period_s"])
        if (auto v = c.number(n["heartbeat_period_s"], path + ".heartbeat_period_s"))
          if (c.inRange(n["heartbeat_period_s"], path + ".heartbeat_period_s", *v, 0.0, 3600.0,
                        "s"))
            cc.heartbeat_period_s = *v;
      if (n["queue_limit"])
        if (auto v = c.integer(n["queue_limit"], path + ".queue_limit"))
          if (c.inRange(n["queue_limit"], path + ".queue_limit", static_cast<double>(*v), 0.0, 1e7,
                        "tasks"))
            cc.queue_limit = static_cast<std::size_t>(*v);
      cc.heartbeat_topic = resolveTopic("{instance}/heartbeat", cfg.vehicle, inst);
      cfg.components[inst] = std::move(cc);
    }
  }

  // nodes
  std::map<std::string, std::vector<std::string>> placed;  // component -> nodes
  if (!root["nodes"]) {
    c.add(root, "nodes", "required key missing", "");
  } else if (c.anyMap(root["nodes"], "nodes")) {
    if (root["nodes"].size() == 0) c.add(root["nodes"], "nodes", "must list at least one node", "");
    for (const auto& kv : root["nodes"]) {
      const std::string nname = kv.first.Scalar();
      const std::string path = "nodes." + nname;
      if (!isIdentifier(nname)) {
        c.add(kv.first, "nodes", std::string("node name ") + kIdentifierRule, quoted(nname));
        continue;
      }
      const YAML::Node n = kv.second;
      if (!c.map(n, path, {"components", "respawn", "max_respawns", "transport"})) continue;
      NodeConfig nc;
      nc.name = nname;
      nc.transport = cfg.transport;
      if (!n["components"]) {
        c.add(n, path + ".components", "required key missing", "");
      } else if (auto list = c.strings(n["components"], path + ".components")) {
        if (list->empty())
          c.add(n["components"], path + ".components", "must name at least one component", "[]");
        for (std::size_t i = 0; i < list->size(); ++i) {
          const std::string& comp = (*list)[i];
          const std::string ipath = path + ".components[" + std::to_string(i) + "]";
          if (!root["components"] || !root["components"].IsMap() || !root["components"][comp]) {
            c.add(n["components"][i], ipath, "names no component of this file", "'" + comp + "'");
            continue;
          }
          if (std::find(nc.components.begin(), nc.components.end(), comp) != nc.components.end()) {
            c.add(n["components"][i], ipath, "lists the component twice", "'" + comp + "'");
            continue;
          }
          nc.components.push_back(comp);
          placed[comp].push_back(nname);
        }
      }
      if (n["respawn"])
        if (auto b = c.boolean(n["respawn"], path + ".respawn")) nc.respawn = *b;
      if (n["max_respawns"])
        if (auto v = c.integer(n["max_respawns"], path + ".max_respawns"))
          if (c.inRange(n["max_respawns"], path + ".max_respawns", static_cast<double>(*v), 0, 1000,
                        ""))
            nc.max_respawns = static_cast<int>(*v);
      if (n["transport"]) parseTransport(c, n["transport"], path + ".transport", nc.transport);
      cfg.nodes.push_back(std::move(nc));
    }
  }
  if (root["components"] && root["components"].IsMap() && root["nodes"] && root["nodes"].IsMap()) {
    for (const auto& kv : root["components"]) {
      const std::string inst = kv.first.Scalar();
      if (!isIdentifier(inst)) continue;  // refused above, not placed
      const auto it = placed.find(inst);
      if (it == placed.end())
        c.add(kv.first, "components." + inst,
              "is in no node (list it under nodes.<name>.components)", "");
      else if (it->second.size() > 1)
        c.add(kv.first, "components." + inst,
              "is in more than one node (" + joinKeys(it->second) + "); a component runs once", "");
    }
  }

  // Topics across components: one type per topic, QoS overrides applied and compatible.
  struct End {
    std::string who;
    const TopicBinding* b;
  };
  std::map<std::string, std::vector<End>> by_topic;
  std::vector<TopicBinding> heartbeats;  // published by the runtime for every component
  heartbeats.reserve(cfg.components.size());
  for (auto& [inst, cc] : cfg.components)
    if (cc.heartbeat_period_s > 0) {
      heartbeats.push_back({"heartbeat", QosRole::kHealth, cc.heartbeat_topic,
                            WireTraits<msg::Heartbeat>::name, Direction::kPublish,
                            defaultQos(QosRole::kHealth)});
      by_topic[cc.heartbeat_topic].push_back({inst + ".heartbeat", &heartbeats.back()});
    }
  for (auto& [inst, cc] : cfg.components)
    for (auto& b : cc.topics) {
      auto q = qos_overrides.find(b.topic);
      if (q != qos_overrides.end()) {
        q->second.apply(b.qos);
        q->second.used = true;
      }
      by_topic[b.topic].push_back({inst + "." + b.role, &b});
    }
  // Where to point at for an endpoint: its remap entry when it has one, else the component.
  auto endpointNode = [&](const std::string& inst, const std::string& role) {
    const YAML::Node comp = root["components"][inst];
    return comp["topics"] && comp["topics"].IsMap() && comp["topics"][role] ? comp["topics"][role]
                                                                            : comp;
  };
  for (const auto& [topic, ends] : by_topic) {
    const End* pub = nullptr;
    for (const auto& e : ends)
      if (e.b->direction == Direction::kPublish) {
        const std::string inst = e.who.substr(0, e.who.find('.'));
        if (pub && pub->b->type_name != e.b->type_name)
          c.add(endpointNode(inst, e.b->role), "components." + inst + ".topics." + e.b->role,
                "topic '" + topic + "' is already published as " + pub->b->type_name + " by " +
                    pub->who + "; one topic carries one type",
                e.b->type_name);
        if (!pub) pub = &e;
      }
    if (!pub) continue;
    for (const auto& e : ends) {
      if (e.b->direction != Direction::kSubscribe) continue;
      const std::string inst = e.who.substr(0, e.who.find('.'));
      const YAML::Node where = endpointNode(inst, e.b->role);
      if (e.b->type_name != pub->b->type_name) {
        c.add(where, "components." + inst + ".topics." + e.b->role,
              "subscribes to '" + topic + "' as " + e.b->type_name + ", but " + pub->who +
                  " publishes it as " + pub->b->type_name,
              e.b->type_name);
        continue;
      }
      const QosSettings& w = pub->b->qos;
      const QosSettings& r = e.b->qos;
      std::string why;
      if (r.reliable && !w.reliable)
        why = "the reader asks for reliable, the writer is best_effort";
      if (r.transient_local && !w.transient_local)
        why = "the reader asks for transient_local, the writer is volatile";
      if (r.deadline_ns > 0 && w.deadline_ns > r.deadline_ns)
        why = "the writer's deadline is longer than the reader's";
      if (!why.empty())
        c.add(where, "components." + inst + ".topics." + e.b->role,
              "QoS incompatible with " + pub->who + " on '" + topic + "': " + why +
                  " (they would never match)",
              "");
    }
  }
  for (const auto& [topic, q] : qos_overrides)
    if (!q.used)
      c.add(q.node, q.path, "no component of this file publishes or subscribes this topic",
            "'" + topic + "'");

  // Rules across components (a component type's own check of the whole file).
  if (c.issues.empty())
    for (const auto& [inst, cc] : cfg.components)
      if (const ComponentSpec* spec = registry.find(cc.type); spec && spec->check)
        for (const auto& [path, rule] : spec->check(cfg, inst)) {
          const YAML::Node n = root["components"][inst];
          c.add(n, "components." + inst + "." + path, rule, "");
        }

  if (c.issues.empty())
    for (auto& [inst, cc] : cfg.components)
      if (const ComponentSpec* spec = registry.find(cc.type); spec && spec->subscribes_by_name)
        cc.by_name_subscriptions = spec->subscribes_by_name(cfg, inst);

  // A cycle of data topics (a relay onto its own input, two components feeding each other):
  // each waits for the other's data, or feeds back its own, until --duration. Heartbeats and the
  // master's commands (answers to the locals' own states) are not data.
  if (c.issues.empty())
    if (const auto cycle = dataTopicCycle(cfg); !cycle.empty())
      c.add(root["components"][cycle.front().first], "components." + cycle.front().first,
            "its data topics form a cycle: " + describeCycle(cycle) +
                " (each would wait for the other's data, or feed back its own): break it",
            "");

  // The test harness gives every test process its own domain.
  try {
    if (const auto d = domainFromEnvironment()) cfg.domain = *d;
  } catch (const std::invalid_argument&) {
    c.issues.push_back({"FUSION_DOMAIN_ID", 0, 0, "domain",
                        "must be an integer in 0.." + std::to_string(kMaxDomainId),
                        std::getenv("FUSION_DOMAIN_ID")});
  }

  if (!c.issues.empty()) throw LaunchError(c.issues);
  if (cfg.security.enabled)
    for (auto& n : cfg.nodes)
      n.transport.security = securityFiles(cfg.security.directory, "nodes", n.name);
  YAML::Emitter out;
  out << root;
  cfg.effective_yaml = out.c_str();
  return cfg;
}

}  // namespace

// Every shape problem is meant to be reported by the checks; one they miss (found by
// tests/fuzz/fuzz_launch: a topic looked up in a `topics:` that is a scalar) still ends as a
// located error instead of an exception nobody expects.
static LaunchConfig loadGuarded(const std::string& text, const std::string& name,
                                const std::vector<std::string>& sets, bool is_file) {
  try {
    return load(text, name, sets, is_file);
  } catch (const YAML::Exception& e) {
    throw LaunchError({{name, e.mark.line + 1, e.mark.column + 1, "",
                        "not a launch file of this shape: " + e.msg, ""}});
  }
}

LaunchConfig loadLaunchFile(const std::string& path, const std::vector<std::string>& sets) {
  return loadGuarded(path, path, sets, true);
}

LaunchConfig loadLaunchString(const std::string& yaml, const std::string& name,
                              const std::vector<std::string>& sets) {
  return loadGuarded(yaml, name, sets, false);
}

std::string LaunchConfig::describe() const {
  std::ostringstream os;
  auto transportLine = [](const TransportConfig& t) {
    std::ostringstream s;
    s << (t.shared_memory ? "shm + " : "") << "udp[";
    for (std::size_t i = 0; i < t.interfaces.size(); ++i)
      s << (i ? "," : "") << t.interfaces[i];
    s << "] peers[";
    for (std::size_t i = 0; i < t.initial_peers.size(); ++i)
      s << (i ? "," : "") << t.initial_peers[i];
    s << "]";
    if (!t.discovery_server.empty()) s << " server " << t.discovery_server;
    return s.str();
  };
  os << "launch file " << file << "\n";
  for (const auto& o : overrides)
    os << "  --set " << o << "\n";
  os << "vehicle " << vehicle << ", domain " << domain << ", log level " << log_level << "\n";
  os << "transport " << transportLine(transport) << "\n";
  if (security.enabled) {
    os << "security " << security.directory << ": rtps " << toString(security.rtps)
       << ", discovery " << toString(security.discovery);
    for (const auto& [role, p] : security.protection)
      os << ", " << toString(role) << " " << toString(p);
    os << " (shared memory off: UDP only)\n";
  }
  for (const auto& n : nodes) {
    os << "node " << n.name
       << (n.respawn ? " (respawn, max " + std::to_string(n.max_respawns) + ")" : "");
    if (!(n.transport.interfaces == transport.interfaces &&
          n.transport.initial_peers == transport.initial_peers &&
          n.transport.shared_memory == transport.shared_memory &&
          n.transport.discovery_server == transport.discovery_server))
      os << " transport " << transportLine(n.transport);
    os << "\n";
    for (const auto& name : n.components) {
      const ComponentConfig& cc = components.at(name);
      os << "  component " << cc.name << " : " << cc.type << "\n";
      for (const auto& [k, v] : cc.params.all())
        os << "    " << (cc.param_is_default.at(k) ? "  " : "* ") << k << " = "
           << formatParamValue(v) << "\n";
      for (const auto& t : cc.topics) {
        os << "    " << (t.direction == Direction::kPublish ? "pub " : "sub ") << t.role << " -> "
           << t.topic << " [" << t.type_name << ", "
           << (t.qos.reliable ? "reliable" : "best_effort") << ", "
           << (t.qos.transient_local ? "transient_local" : "volatile") << ", depth "
           << t.qos.history_depth;
        if (t.qos.deadline_ns) os << ", deadline " << t.qos.deadline_ns / 1e6 << " ms";
        if (t.qos.liveliness_lease_ns) os << ", lease " << t.qos.liveliness_lease_ns / 1e6 << " ms";
        os << "]\n";
      }
      if (cc.heartbeat_period_s > 0)
        os << "    pub heartbeat -> " << cc.heartbeat_topic << " every " << cc.heartbeat_period_s
           << " s\n";
    }
  }
  os << "(* = set in the launch file; others are defaults)\n";
  return os.str();
}

bool dataPaced(const LaunchConfig& cfg, const std::string& topic) {
  int publishers = 0;
  for (const auto& [inst, cc] : cfg.components)
    for (const auto& b : cc.topics) {
      if (b.direction != Direction::kPublish || b.topic != topic) continue;
      ++publishers;
      const auto& all = cc.params.all();
      if (!all.count("speed") || cc.params.getDouble("speed") != 0) return false;
    }
  return publishers > 0;
}

std::vector<std::string> publishersOf(const LaunchConfig& cfg, const std::string& topic) {
  std::vector<std::string> out;
  for (const auto& [inst, cc] : cfg.components)
    for (const auto& b : cc.topics)
      if (b.direction == Direction::kPublish && b.topic == topic) {
        out.push_back(inst);
        break;
      }
  return out;
}

std::map<std::string, RecordedComponent> readRecordedComponents(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  const YAML::Node comps = root["components"];
  if (!comps || !comps.IsMap()) throw std::runtime_error(path + ": no `components` map");
  std::map<std::string, RecordedComponent> out;
  for (const auto& c : comps) {
    RecordedComponent rc;
    const YAML::Node body = c.second;
    if (!body.IsMap()) continue;
    if (body["type"] && body["type"].IsScalar()) rc.type = body["type"].Scalar();
    const YAML::Node params = body["parameters"];
    if (params && params.IsMap())
      for (const auto& p : params) {
        const std::string key = p.first.Scalar();
        if (p.second.IsScalar()) {
          rc.scalars[key] = p.second.Scalar();
        } else if (p.second.IsSequence()) {
          std::vector<double> v;
          bool numbers = true;
          for (const auto& e : p.second) {
            try {
              v.push_back(e.as<double>());
            } catch (const YAML::Exception&) {
              numbers = false;
              break;
            }
          }
          if (numbers) rc.number_lists[key] = v;
        }
      }
    out[c.first.Scalar()] = rc;
  }
  return out;
}

}  // namespace fusion::runtime
