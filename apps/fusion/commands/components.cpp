// `fusion components [TYPE]`: the registered component types, or one type's schema.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/schema.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

void printType(const rt::ComponentSpec& s) {
  fmt::print("{} — {}\n\nparameters:\n", s.type, s.summary);
  for (const auto& p : s.params)
    fmt::print("  {:<24} {:<14} default {:<18} {:<22} {:<8} {}\n", p.name, rt::toString(p.type),
               p.required ? "(required)" : rt::formatParamValue(p.default_value),
               rt::formatParamRange(p), p.unit, p.description);
  fmt::print("\ntopics:\n");
  for (const auto& t : s.topics)
    fmt::print("  {:<12} {:<9} {:<28} {:<30} qos {:<8} {}\n", t.role,
               t.direction == rt::Direction::kPublish ? "publish" : "subscribe", t.type_name,
               rt::topicPattern(t.type_name, t.default_topic),
               rt::isRos2Type(t.type_name) ? "ros2" : rt::toString(t.qos), t.description);
  fmt::print("  {:<12} {:<9} {:<28} <vehicle>/{:<20} qos {:<8} {}\n", "heartbeat", "publish",
             rt::WireTraits<fusion::msg::Heartbeat>::name, "{instance}/heartbeat", "health",
             "liveness, health status and counters (every heartbeat_period_s)");
}

}  // namespace

Command addComponents(CLI::App& parent) {
  struct Args {
    std::string type;
    bool markdown = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("components",
                                        "the component types, or one type's parameters and topics");
  CLI::Option* type = app->add_option("TYPE", a->type, "a component type (e.g. ins_filter)");
  app->add_flag("--markdown", a->markdown,
                "print them as the Markdown tables of the reference part of the type's README\n"
                "(components/TYPE/README.md; test_component_readmes keeps the two in sync)")
      ->needs(type);
  app->footer(
      "Without TYPE: every registered component type with its summary. With TYPE: its\n"
      "parameters (type, default, bounds, unit, description) and topics (role, direction,\n"
      "type, default topic, QoS role).");
  return {app, [a] {
            const auto& reg = rt::ComponentRegistry::instance();
            if (a->type.empty()) {
              for (const auto& t : reg.types())
                fmt::print("{:<24} {}\n", t, reg.find(t)->summary);
              return 0;
            }
            const rt::ComponentSpec* s = reg.find(a->type);
            if (!s) {
              std::string known;
              for (const auto& t : reg.types())
                known += " " + t;
              throw UsageError("unknown component type '" + a->type + "' (known:" + known + ")");
            }
            if (a->markdown)
              fmt::print("{}", rt::describeMarkdown(*s));
            else
              printType(*s);
            return 0;
          }};
}

}  // namespace fusion::cli
