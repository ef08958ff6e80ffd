// `fusion check FILE`: validate a launch file and print its effective configuration.
#include <fmt/core.h>

#include <iostream>
#include <memory>

#include "command.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/security.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

Command addCheck(CLI::App& parent) {
  struct Args {
    std::string file;
    std::vector<std::string> sets;
  };
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "check", "validate a launch file and print the effective configuration");
  app->add_option("FILE", a->file, "the launch file")->required();
  addSets(*app, a->sets);
  app->footer(
      "Validates FILE against the registered component schemas and, when it has a `security:`\n"
      "block, its security folder (files present, certificates valid and signed by its CA, keys\n"
      "matching, signatures verified, one identity per node and none for a node the file lacks,\n"
      "permissions granting every topic each node uses), and prints the effective\n"
      "configuration: nodes, components, every parameter (* = set in the file), every topic\n"
      "with its resolved name, type and QoS. All problems are reported at once, as\n"
      "FILE:LINE:COL: KEY: RULE. Exit code 0 when valid, 2 otherwise.");
  return {app, [a] {
            const rt::LaunchConfig cfg = rt::loadLaunchFile(a->file, a->sets);
            if (auto issues = rt::checkSecurity(cfg); !issues.empty())
              throw rt::LaunchError(issues);
            for (const auto& w : rt::securityWarnings(cfg))
              std::cerr << "warning: " << w << "\n";
            fmt::print("{}OK: {} component(s) in {} node(s)\n", cfg.describe(),
                       cfg.components.size(), cfg.nodes.size());
            return 0;
          }};
}

}  // namespace fusion::cli
