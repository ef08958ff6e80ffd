// The launch file's components: type, parameters (with parameter files such as a calibration
// file, their keys as if set in the launch file), topics, heartbeat and queue.
#include "launch_detail.hpp"

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::runtime::launch_detail {

namespace {

// The type's defaults, then the launch file's own parameters of one component over them.
void parseParameters(Ctx& c, const YAML::Node& n, const std::string& path,
                     const ComponentSpec* spec, ComponentConfig& cc,
                     std::map<std::string, ParamValue>& values) {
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
}

// Parameter files (a calibration file): their keys as if set in the launch file, checked the same
// way; a key set in both places is a problem.
void mergeParameterFiles(Ctx& c, const YAML::Node& n, const std::string& path,
                         const ComponentSpec* spec, ComponentConfig& cc,
                         std::map<std::string, ParamValue>& values) {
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
      c.add(n, path + ".parameters." + p.name, "required parameter missing (" + p.description + ")",
            "");
}

// The type's topic roles, remapped by the file's `topics:`, resolved for this vehicle.
void bindTopics(Ctx& c, const YAML::Node& n, const std::string& path, const ComponentSpec* spec,
                const LaunchConfig& cfg, const std::string& inst, ComponentConfig& cc) {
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
}

}  // namespace

void parseComponents(Ctx& c, YAML::Node& root, LaunchConfig& cfg) {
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
      std::map<std::string, ParamValue> values;
      parseParameters(c, n, path, spec, cc, values);
      mergeParameterFiles(c, n, path, spec, cc, values);
      cc.params = Params(values);
      bindTopics(c, n, path, spec, cfg, inst, cc);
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
}

}  // namespace fusion::runtime::launch_detail
