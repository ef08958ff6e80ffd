#pragma once
// The stages of the launch-file loader, shared by core/runtime/src/launch*.cpp only. load()
// (launch.cpp) runs them in order: strict YAML and --set (launch_yaml.cpp), the header sections
// (launch_sections.cpp), the components with their parameters and parameter files
// (launch_components.cpp), node placement (launch_nodes.cpp), the topic graph and the rules
// across components (launch_graph.cpp); the field helpers they share are launch_fields.cpp and
// Ctx below. Every stage adds its problems to the Ctx, located, and goes on.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "fusion/runtime/launch.hpp"

namespace fusion::runtime::launch_detail {

// Names are checked by hand, not with std::regex: libstdc++'s regex recurses per character and a
// 50,000-character vehicle name overflowed the stack (SIGSEGV in `fusion check`).
constexpr std::size_t kMaxIdentifier = 64, kMaxTopic = 200;
const char* const kIdentifierRule = "must match [a-z][a-z0-9_]* (at most 64 characters)";

bool isIdentifier(const std::string& s);
// /?seg(/seg)*, seg = [A-Za-z0-9_{}]+, at most kMaxTopic characters.
bool isTopicName(const std::string& s);
// A value as a message shows it: quoted, long ones cut (a message must stay readable).
std::string quoted(const std::string& v);
// A path the filesystem cannot take (PATH_MAX 4096, NAME_MAX 255 on Linux), said with the rule
// instead of a filesystem_error later.
std::string pathLengthProblem(const std::string& p);
std::string show(const YAML::Node& n);
std::string joinKeys(const std::vector<std::string>& keys);

// The loader's state: the file, the --set keys, the problems found so far, and the field
// helpers that check a value's shape and add a located problem when it is wrong.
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

// A `qos:` entry of the file, applied to the topic's endpoints by checkTopicGraph.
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

// launch_yaml.cpp: one strict YAML document, and --set KEY=VALUE applied to it.
extern const std::vector<std::string> kRootKeys;
YAML::Node parseLaunchYaml(const std::string& text, const std::string& name, bool is_file);
void applyOverride(Ctx& c, YAML::Node& root, const std::string& arg);

// launch_fields.cpp: a parameter's value checked against its declaration.
std::optional<ParamValue> parseParam(Ctx& c, const YAML::Node& n, const std::string& path,
                                     const ParamSpec& spec);

// launch_sections.cpp: vehicle, domain, log_level, transport, security and qos; returns the qos
// overrides by resolved topic.
void parseTransport(Ctx& c, const YAML::Node& n, const std::string& path, TransportConfig& t);
void parseSecurity(Ctx& c, const YAML::Node& n, SecurityConfig& sec);
QosOverride parseQos(Ctx& c, const YAML::Node& n, const std::string& path);
std::map<std::string, QosOverride> parseHeader(Ctx& c, YAML::Node& root, LaunchConfig& cfg);

// launch_components.cpp: every component, its parameters (and parameter files) and topics.
void parseComponents(Ctx& c, YAML::Node& root, LaunchConfig& cfg);

// launch_nodes.cpp: the nodes, and every component in exactly one of them.
void parseNodes(Ctx& c, YAML::Node& root, LaunchConfig& cfg);

// launch_graph.cpp: one type per topic, QoS overrides applied and compatible; then (on a file
// without problems so far) the component types' own rules, their by-name subscriptions and the
// data-topic cycle check.
void checkTopicGraph(Ctx& c, YAML::Node& root, LaunchConfig& cfg,
                     std::map<std::string, QosOverride>& qos_overrides);
void checkAcrossComponents(Ctx& c, YAML::Node& root, LaunchConfig& cfg);

}  // namespace fusion::runtime::launch_detail
