// The topic graph of a launch file: topic names resolved, one type per topic, QoS overrides
// applied and compatible, the component types' rules across the file, no cycle of data topics;
// and the questions asked of it later (which topics are data-paced, who publishes one).
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "launch_detail.hpp"

namespace fusion::runtime {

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

namespace launch_detail {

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

void checkTopicGraph(Ctx& c, YAML::Node& root, LaunchConfig& cfg,
                     std::map<std::string, QosOverride>& qos_overrides) {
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
}

void checkAcrossComponents(Ctx& c, YAML::Node& root, LaunchConfig& cfg) {
  const auto& registry = ComponentRegistry::instance();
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
}

}  // namespace launch_detail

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

}  // namespace fusion::runtime
