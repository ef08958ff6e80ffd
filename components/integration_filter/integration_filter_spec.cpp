// The integration filter's description: its parameters (with the checks across them) and
// topics (integration_filter.cpp is the component).
#include "integration_filter_spec.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"

namespace fusion::components::integration_filter {

using runtime::ComponentSpec;
using runtime::Direction;
using runtime::ParamSpec;
using runtime::QosRole;

ComponentSpec describe() {
  ComponentSpec s;
  s.summary = "federated master: information-weighted fusion of local filters, isolation, resets";
  s.params = {
      ParamSpec::String("locals", "")
          .mandatory()
          .doc("comma-separated instance names of the local filters (ins_filter)"),
      ParamSpec::DoubleList("betas", {})
          .mandatory()
          .range(1e-6, 1)
          .doc("information share of each local, in the order of `locals`"),
      ParamSpec::Double("beta_master", 0.0)
          .range(0, 1)
          .doc("the master's own share; sum(betas) + beta_master must be 1"),
      ParamSpec::String("mode", "no_reset")
          .oneOf({"no_reset", "fusion_reset"})
          .doc("no_reset: locals never reset (most fault tolerant); fusion_reset: x_f, P_f go "
               "back"),
      ParamSpec::Double("rate_hz", 1.0)
          .range(0.01, 100)
          .withUnit("Hz")
          .doc("fusion rate, on an exact sample-time grid: its period must be a whole multiple of "
               "every local's publish period (checked before launch)"),
      ParamSpec::Double("dead_after_s", 10.0)
          .range(0.05, 3600)
          .withUnit("s")
          .doc("a local that sends nothing for this much wall time while the master waits on it "
               "(another local is past the next grid time; counted from when the waiting "
               "began) is taken as dead, as is one whose NavState writer DDS reports gone "
               "(liveliness lost, or unmatched); not waited for until it sends again. Only a "
               "dead, hung or cut-off process changes the fused result: a local that has no "
               "estimate says so in its stream. Above the longest stall a loaded machine can "
               "give a live process"),
      ParamSpec::Double("unused_warning_s", 60)
          .range(1, 1e6)
          .withUnit("s")
          .doc("warn when a local has not been fused for this long of data time while the master "
               "fuses others"),
      ParamSpec::Double("consistency_probability", 0.999)
          .range(0.5, 1)
          .doc("chi-square test of each local against the fused estimate (9 dof)"),
      ParamSpec::Int("isolate_after", 3)
          .range(1, 1000)
          .doc("consecutive failed tests that isolate a local"),
      ParamSpec::Int("readmit_after", 5)
          .range(1, 1000)
          .doc("consecutive passed tests that re-admit it"),
      ParamSpec::Double("suspect_s", 30)
          .range(0, 3600)
          .withUnit("s")
          .doc("a local that re-centred on a measurement its gate had rejected (its reset rule; "
               "NavState.recentred_counter) within this long is blamed first: when it fails "
               "the consistency test it is left out at once and the others fused without it "
               "(with two locals the test alone cannot tell which one is wrong)"),
  };
  s.removed = {
      {"max_age_s",
       "the master no longer judges a local silent by another local's lead (that depended on "
       "delivery timing): a local's own stream says when it has no estimate, and dead_after_s "
       "(wall time) finds a dead process"}};
  s.topics = {
      {"nav", Direction::kPublish, runtime::WireTraits<msg::NavState>::name, "{instance}/nav",
       QosRole::kEstimate, "fused estimate"},
      {"health", Direction::kPublish, runtime::WireTraits<msg::FilterHealth>::name,
       "{instance}/health", QosRole::kHealth, "which locals were used and why any was not"},
      {"reset", Direction::kPublish, runtime::WireTraits<msg::FusionCommand>::name,
       "{instance}/reset", QosRole::kCommand, "fusion resets (fusion_reset mode)"},
  };
  s.subscribes_by_name = [](const runtime::LaunchConfig& cfg, const std::string& inst) {
    std::vector<std::string> topics;
    for (const auto& local : runtime::splitList(cfg.components.at(inst).params.getString("locals")))
      if (const auto it = cfg.components.find(local); it != cfg.components.end())
        if (const runtime::TopicBinding* b = it->second.topic("nav")) topics.push_back(b->topic);
    return topics;
  };
  s.check = [](const runtime::LaunchConfig& cfg, const std::string& inst) {
    std::vector<std::pair<std::string, std::string>> out;
    const auto& p = cfg.components.at(inst).params;
    const auto locals = runtime::splitList(p.getString("locals"));
    const auto& betas = p.getDoubleList("betas");
    if (betas.size() != locals.size())
      out.push_back({"parameters.betas", "needs one beta per local (" +
                                             std::to_string(locals.size()) + " locals, " +
                                             std::to_string(betas.size()) + " betas)"});
    double sum = p.getDouble("beta_master");
    for (double b : betas)
      sum += b;
    if (std::abs(sum - 1.0) > 1e-6)
      out.push_back({"parameters.betas",
                     "sum(betas) + beta_master must be 1 (got " + std::to_string(sum) + ")"});
    for (std::size_t i = 0; i < locals.size(); ++i) {
      const auto it = cfg.components.find(locals[i]);
      if (it == cfg.components.end()) {
        out.push_back({"parameters.locals", "unknown component '" + locals[i] + "'"});
        continue;
      }
      if (it->second.type != "ins_filter") {
        out.push_back({"parameters.locals",
                       "'" + locals[i] + "' is a " + it->second.type + ", not an ins_filter"});
        continue;
      }
      const int64_t master_ns = std::llround(1e9 / p.getDouble("rate_hz"));
      const int64_t local_ns = std::llround(1e9 / it->second.params.getDouble("publish_rate_hz"));
      if (master_ns % local_ns != 0)
        out.push_back({"parameters.rate_hz",
                       "the master fuses at grid times every local publishes: its period (" +
                           std::to_string(master_ns) + " ns) must be a whole multiple of " +
                           locals[i] + ".publish_rate_hz's period (" + std::to_string(local_ns) +
                           " ns); e.g. a local publish rate that is a whole multiple of rate_hz"});
      if (i < betas.size() && std::abs(it->second.params.getDouble("beta") - betas[i]) > 1e-9)
        out.push_back({"parameters.betas", "beta of " + locals[i] + " is " +
                                               std::to_string(it->second.params.getDouble("beta")) +
                                               " in its own parameters but " +
                                               std::to_string(betas[i]) + " here"});
    }
    return out;
  };
  return s;
}

nav::FederatedMasterConfig masterConfig(const runtime::Params& p) {
  nav::FederatedMasterConfig c;
  c.locals = runtime::splitList(p.getString("locals"));
  c.period_ns = std::llround(1e9 / p.getDouble("rate_hz"));
  c.consistency_probability = p.getDouble("consistency_probability");
  c.isolate_after = static_cast<int>(p.getInt("isolate_after"));
  c.readmit_after = static_cast<int>(p.getInt("readmit_after"));
  c.suspect_ns = std::llround(p.getDouble("suspect_s") * 1e9);
  return c;
}

}  // namespace fusion::components::integration_filter
