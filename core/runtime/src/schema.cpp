#include "fusion/runtime/schema.hpp"

#include <sstream>
#include <stdexcept>

#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::runtime {

const char* toString(ParamType t) {
  switch (t) {
    case ParamType::kBool:
      return "bool";
    case ParamType::kInt:
      return "int";
    case ParamType::kDouble:
      return "double";
    case ParamType::kString:
      return "string";
    case ParamType::kDoubleList:
      return "list of double";
    case ParamType::kStringMap:
      return "map of string";
  }
  return "?";
}

const char* toString(QosRole r) {
  switch (r) {
    case QosRole::kSensor:
      return "sensor";
    case QosRole::kEstimate:
      return "estimate";
    case QosRole::kCommand:
      return "command";
    case QosRole::kHealth:
      return "health";
  }
  return "?";
}

std::string formatParamValue(const ParamValue& v) {
  std::ostringstream os;
  os.precision(12);
  if (auto b = std::get_if<bool>(&v)) {
    os << (*b ? "true" : "false");
  } else if (auto i = std::get_if<int64_t>(&v)) {
    os << *i;
  } else if (auto d = std::get_if<double>(&v)) {
    os << *d;
  } else if (auto s = std::get_if<std::string>(&v)) {
    os << '"' << *s << '"';
  } else if (auto l = std::get_if<std::vector<double>>(&v)) {
    os << '[';
    for (std::size_t k = 0; k < l->size(); ++k)
      os << (k ? ", " : "") << (*l)[k];
    os << ']';
  } else if (auto m = std::get_if<StringMap>(&v)) {
    os << '{';
    bool first = true;
    for (const auto& [k, val] : *m) {
      os << (first ? "" : ", ") << k << ": \"" << val << '"';
      first = false;
    }
    os << '}';
  }
  return os.str();
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

namespace {
ParamSpec makeSpec(std::string name, ParamType type, ParamValue def) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.default_value = std::move(def);
  return p;
}
}  // namespace

ParamSpec ParamSpec::Bool(std::string name, bool def) {
  return makeSpec(std::move(name), ParamType::kBool, def);
}
ParamSpec ParamSpec::Int(std::string name, int64_t def) {
  return makeSpec(std::move(name), ParamType::kInt, def);
}
ParamSpec ParamSpec::Double(std::string name, double def) {
  return makeSpec(std::move(name), ParamType::kDouble, def);
}
ParamSpec ParamSpec::String(std::string name, std::string def) {
  return makeSpec(std::move(name), ParamType::kString, std::move(def));
}
ParamSpec ParamSpec::Map(std::string name, StringMap def) {
  return makeSpec(std::move(name), ParamType::kStringMap, std::move(def));
}
ParamSpec& ParamSpec::mergesParameters() {
  merges_parameters = true;
  return inputPath();
}

ParamSpec& ParamSpec::validatedBy(std::function<std::string(const std::string& path)> v) {
  validator = std::move(v);
  if (path == Path::kOutput) return *this;  // an output path: checked, need not exist yet
  return inputPath();
}

ParamSpec& ParamSpec::inputPath() {
  path = Path::kInput;
  return *this;
}
ParamSpec& ParamSpec::outputPath() {
  path = Path::kOutput;
  return *this;
}
ParamSpec ParamSpec::DoubleList(std::string name, std::vector<double> def) {
  return makeSpec(std::move(name), ParamType::kDoubleList, std::move(def));
}
ParamSpec& ParamSpec::range(std::optional<double> lo, std::optional<double> hi) {
  min = lo;
  max = hi;
  return *this;
}
ParamSpec& ParamSpec::withUnit(std::string u) {
  unit = std::move(u);
  return *this;
}
ParamSpec& ParamSpec::doc(std::string d) {
  description = std::move(d);
  return *this;
}
ParamSpec& ParamSpec::oneOf(std::vector<std::string> c) {
  choices = std::move(c);
  return *this;
}
ParamSpec& ParamSpec::size(int n) {
  list_size = n;
  return *this;
}
ParamSpec& ParamSpec::mandatory() {
  required = true;
  return *this;
}

const ParamValue& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    throw std::logic_error("parameter '" + name + "' is not declared in the component's schema");
  return it->second;
}

template <typename T>
static const T& typed(const ParamValue& v, const std::string& name, const char* want) {
  if (auto p = std::get_if<T>(&v)) return *p;
  throw std::logic_error("parameter '" + name + "' is not of type " + want);
}

bool Params::getBool(const std::string& n) const {
  return typed<bool>(at(n), n, "bool");
}
int64_t Params::getInt(const std::string& n) const {
  return typed<int64_t>(at(n), n, "int");
}
double Params::getDouble(const std::string& n) const {
  const ParamValue& v = at(n);
  if (auto i = std::get_if<int64_t>(&v)) return static_cast<double>(*i);
  return typed<double>(v, n, "double");
}
const std::string& Params::getString(const std::string& n) const {
  return typed<std::string>(at(n), n, "string");
}
const std::vector<double>& Params::getDoubleList(const std::string& n) const {
  return typed<std::vector<double>>(at(n), n, "list of double");
}
const StringMap& Params::getMap(const std::string& n) const {
  return typed<StringMap>(at(n), n, "map of string");
}

const ParamSpec* ComponentSpec::findParam(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

const TopicSpec* ComponentSpec::findTopic(const std::string& role) const {
  for (const auto& t : topics)
    if (t.role == role) return &t;
  return nullptr;
}

ComponentRegistry& ComponentRegistry::instance() {
  static ComponentRegistry registry;
  return registry;
}

bool ComponentRegistry::add(ComponentSpec spec) {
  if (specs_.count(spec.type))
    throw std::logic_error("component type '" + spec.type + "' registered twice");
  const std::string key = spec.type;
  specs_.emplace(key, std::move(spec));
  return true;
}

const ComponentSpec* ComponentRegistry::find(const std::string& type) const {
  auto it = specs_.find(type);
  return it == specs_.end() ? nullptr : &it->second;
}

std::vector<std::string> ComponentRegistry::types() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : specs_)
    out.push_back(k);
  return out;
}

std::string formatParamRange(const ParamSpec& p) {
  std::ostringstream range;
  range.precision(12);
  if (p.min || p.max) {
    range << '[';
    if (p.min)
      range << *p.min;
    else
      range << "-inf";
    range << ", ";
    if (p.max)
      range << *p.max;
    else
      range << "inf";
    range << ']';
  }
  if (!p.choices.empty()) {
    range << '{';
    for (std::size_t i = 0; i < p.choices.size(); ++i)
      range << (i ? "," : "") << p.choices[i];
    range << '}';
  }
  if (p.list_size >= 0) range << " size " << p.list_size;
  return range.str();
}

namespace {

// A table cell: one line, with the characters Markdown would read as table syntax escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string code(const std::string& text) {
  return text.empty() ? "" : "`" + text + "`";
}

}  // namespace

std::string describeMarkdown(const ComponentSpec& spec) {
  std::ostringstream md;
  md << "### Parameters of `" << spec.type << "`\n\n";
  if (spec.params.empty()) {
    md << "None.\n";
  } else {
    md << "| parameter | type | default | range | unit | meaning |\n";
    md << "|---|---|---|---|---|---|\n";
    for (const auto& p : spec.params) {
      std::string range = formatParamRange(p);
      while (!range.empty() && range.front() == ' ')
        range.erase(range.begin());
      md << "| " << code(p.name) << " | " << toString(p.type) << " | "
         << (p.required ? "(required)" : code(cell(formatParamValue(p.default_value)))) << " | "
         << cell(range) << " | " << cell(p.unit) << " | " << cell(p.description) << " |\n";
    }
  }
  if (!spec.removed.empty()) {
    md << "\nRefused former parameters (a launch file that sets one is refused with this "
          "text):\n\n";
    md << "| former parameter | instead |\n|---|---|\n";
    for (const auto& [name, instead] : spec.removed)
      md << "| " << code(name) << " | " << cell(instead) << " |\n";
  }
  md << "\n### Topics of `" << spec.type << "`\n\n";
  md << "| role | direction | type | default topic | QoS | meaning |\n";
  md << "|---|---|---|---|---|---|\n";
  for (const auto& t : spec.topics)
    md << "| " << code(t.role) << " | "
       << (t.direction == Direction::kPublish ? "publish" : "subscribe") << " | "
       << code(t.type_name) << " | " << code(topicPattern(t.type_name, t.default_topic)) << " | "
       << (isRos2Type(t.type_name) ? "ROS 2 default" : toString(t.qos)) << " | "
       << cell(t.description) << " |\n";
  md << "| `heartbeat` | publish | `" << WireTraits<::fusion::msg::Heartbeat>::name
     << "` | `<vehicle>/{instance}/heartbeat` | health | liveness, health status and counters "
        "(every `heartbeat_period_s`) |\n";
  return md.str();
}

}  // namespace fusion::runtime
