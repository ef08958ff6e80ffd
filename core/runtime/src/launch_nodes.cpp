// The launch file's nodes (processes): their components, respawn, threads and transport; every
// component placed in exactly one.
#include "launch_detail.hpp"

namespace fusion::runtime::launch_detail {

void parseNodes(Ctx& c, YAML::Node& root, LaunchConfig& cfg) {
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
      if (!c.map(n, path, {"components", "respawn", "max_respawns", "threads", "transport"}))
        continue;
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
      if (n["threads"])
        if (auto v = c.integer(n["threads"], path + ".threads"))
          if (c.inRange(n["threads"], path + ".threads", static_cast<double>(*v), 1, 64, ""))
            nc.threads = static_cast<int>(*v);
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
}

}  // namespace fusion::runtime::launch_detail
