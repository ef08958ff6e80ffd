// The launch-file loader: load() runs the stages of launch_detail.hpp in order (YAML and --set,
// header sections, components, nodes, topic graph, rules across components) and turns what they
// found into one LaunchError; the LaunchConfig's own queries.
#include "fusion/runtime/launch.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "fusion/runtime/domain.hpp"
#include "fusion/runtime/security.hpp"
#include "launch_detail.hpp"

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

using namespace launch_detail;  // NOLINT: the loader's own stages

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
  std::map<std::string, QosOverride> qos_overrides = parseHeader(c, root, cfg);
  parseComponents(c, root, cfg);
  parseNodes(c, root, cfg);
  checkTopicGraph(c, root, cfg, qos_overrides);
  checkAcrossComponents(c, root, cfg);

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
       << (n.respawn ? " (respawn, max " + std::to_string(n.max_respawns) + ")" : "")
       << (n.threads > 1 ? " threads " + std::to_string(n.threads) : "");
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
