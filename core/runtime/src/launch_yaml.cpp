// Reading a launch file: one strict YAML document (no duplicate key, no tag, no second
// document, bounded in size and depth) and --set KEY=VALUE applied to it.
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <filesystem>
#include <fstream>

#include "launch_detail.hpp"

namespace fusion::runtime {
namespace launch_detail {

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

}  // namespace launch_detail

void checkYamlSize(const std::string& yaml, const std::string& name) {
  launch_detail::ExpansionCounter counter;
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

}  // namespace fusion::runtime
