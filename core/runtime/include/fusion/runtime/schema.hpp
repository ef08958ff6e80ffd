#pragma once
// What a component type declares about itself: its parameters (type, default, bounds, unit,
// one-line description) and its topics (role, direction, wire type, default name, QoS role).
// The launch-file loader validates every instance against this before anything starts, and
// `fusion components` prints it.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace fusion::runtime {

enum class ParamType { kBool, kInt, kDouble, kString, kDoubleList, kStringMap };
const char* toString(ParamType t);

using StringMap = std::map<std::string, std::string>;
using ParamValue = std::variant<bool, int64_t, double, std::string, std::vector<double>, StringMap>;
std::string formatParamValue(const ParamValue& v);
/// "a,b,,c" -> {"a", "b", "c"}: the items of a comma-separated string parameter.
std::vector<std::string> splitList(const std::string& s);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kDouble;
  ParamValue default_value;
  bool required = false;             // no default: the launch file must set it
  std::optional<double> min, max;    // numeric bounds (inclusive); for lists, on every element
  std::string unit;                  // "Hz", "s", "m", "rad", "" for none
  std::string description;           // one line
  std::vector<std::string> choices;  // allowed values of a string parameter (empty: any)
  int list_size = -1;                // required length of a list parameter (-1: any)
  // A string that names a file or folder: the loader makes a relative path absolute against the
  // launch file's folder, and for an input checks that it exists (a missing file is a load error).
  enum class Path { kNone, kInput, kOutput } path = Path::kNone;
  // An input file whose YAML mapping holds more parameters of this component (a calibration file
  // of `fusion calibrate`): the loader checks each key against this schema, as if it were in the
  // launch file (a key set in both is an error; a top-level `report` is ignored).
  bool merges_parameters = false;
  // An input file whose contents the loader checks too (`fusion check` finds what the component
  // would refuse at start): returns "" when the file is good, else the problem.
  std::function<std::string(const std::string& path)> validator;

  static ParamSpec Bool(std::string name, bool def);
  static ParamSpec Int(std::string name, int64_t def);
  static ParamSpec Double(std::string name, double def);
  static ParamSpec String(std::string name, std::string def);
  static ParamSpec DoubleList(std::string name, std::vector<double> def);
  /// A mapping of names to strings; oneOf() then lists the allowed keys.
  static ParamSpec Map(std::string name, StringMap def = {});
  ParamSpec& range(std::optional<double> lo, std::optional<double> hi);
  ParamSpec& withUnit(std::string u);
  ParamSpec& doc(std::string d);
  ParamSpec& oneOf(std::vector<std::string> c);
  ParamSpec& size(int n);
  ParamSpec& mandatory();
  ParamSpec& inputPath();         // a file or folder that must exist
  ParamSpec& outputPath();        // a file or folder to create
  ParamSpec& mergesParameters();  // an input file of more parameters (implies inputPath)
  /// A path checked by `v` at load time ("" = fine, else the problem). Implies inputPath,
  /// unless outputPath() came first: then it is checked but need not exist.
  ParamSpec& validatedBy(std::function<std::string(const std::string& path)> v);
};

/// Validated parameter values of one component instance.
class Params {
 public:
  Params() = default;
  explicit Params(std::map<std::string, ParamValue> values) : values_(std::move(values)) {}
  bool getBool(const std::string& name) const;
  int64_t getInt(const std::string& name) const;
  double getDouble(const std::string& name) const;  // an int parameter converts
  const std::string& getString(const std::string& name) const;
  const std::vector<double>& getDoubleList(const std::string& name) const;
  const StringMap& getMap(const std::string& name) const;
  const std::map<std::string, ParamValue>& all() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

/// How a topic is delivered; each role has a default QoS (qos.hpp), overridable per topic.
enum class QosRole { kSensor, kEstimate, kCommand, kHealth };
const char* toString(QosRole r);

enum class Direction { kPublish, kSubscribe };

struct TopicSpec {
  std::string role;  // the name the component code uses ("out", "imu", ...)
  Direction direction = Direction::kPublish;
  std::string type_name;      // wire type, e.g. "fusion::msg::Imu"
  std::string default_topic;  // relative to the vehicle; "{instance}" expands to the instance
  QosRole qos = QosRole::kSensor;
  std::string description;
};

class Component;

struct ComponentSpec {
  std::string type;     // registered type name
  std::string summary;  // one line
  std::vector<ParamSpec> params;
  /// Parameters that no longer exist, each with what replaces it: a launch file that still sets
  /// one is refused with that text (not just "unknown parameter").
  std::map<std::string, std::string> removed;
  std::vector<TopicSpec> topics;
  std::function<std::unique_ptr<Component>()> factory;
  /// Optional rules across components, run by the loader once the whole file is parsed (a
  /// master checking its locals' beta): each returned pair is (key path below the instance,
  /// e.g. "parameters.betas", and the rule broken with the values), reported like every other
  /// launch-file problem.
  std::function<std::vector<std::pair<std::string, std::string>>(const struct LaunchConfig&,
                                                                 const std::string& instance)>
      check;
  /// Topics a component subscribes to by resolved name (Component::subscribeTopic), computed
  /// from its parameters: a master's locals, what a recorder records. Part of the launch file's
  /// topic graph, from which DDS-Security permissions are made; the runtime refuses a
  /// subscribeTopic to a topic outside the list (the permissions would not grant it).
  std::function<std::vector<std::string>(const struct LaunchConfig&, const std::string& instance)>
      subscribes_by_name;

  const ParamSpec* findParam(const std::string& name) const;
  const TopicSpec* findTopic(const std::string& role) const;
};

/// A parameter's bounds, allowed values and list length as `fusion components TYPE` prints them
/// ("[0, 60000]", "{auto,on,off}", " size 3"); "" when it has none.
std::string formatParamRange(const ParamSpec& p);

/// The reference part of a component's README, from its spec: the parameters (type, default,
/// range, unit, meaning), the refused former parameters with their replacements, and the topics
/// (role, direction, wire type, default topic, QoS role), heartbeat included. Markdown, one line
/// per row, byte-stable: `fusion components TYPE --markdown` prints it, and a test compares it
/// with the committed README of the type's folder.
std::string describeMarkdown(const ComponentSpec& spec);

/// Every registered component type of this program.
class ComponentRegistry {
 public:
  static ComponentRegistry& instance();
  /// Registers a type; a duplicate name is a programming error (std::logic_error).
  bool add(ComponentSpec spec);
  const ComponentSpec* find(const std::string& type) const;
  std::vector<std::string> types() const;

 private:
  std::map<std::string, ComponentSpec> specs_;
};

/// Registers a component class under a type name. Class must provide
///   static fusion::runtime::ComponentSpec describe();   (summary, params, topics)
/// and be default-constructible.
#define FUSION_REGISTER_COMPONENT(type_name, Class)                                         \
  namespace {                                                                               \
  const bool fusion_component_registered_##Class = [] {                                     \
    ::fusion::runtime::ComponentSpec spec = Class::describe();                              \
    spec.type = type_name;                                                                  \
    spec.factory = [] { return std::unique_ptr<::fusion::runtime::Component>(new Class); }; \
    return ::fusion::runtime::ComponentRegistry::instance().add(std::move(spec));           \
  }();                                                                                      \
  }

}  // namespace fusion::runtime
