// `fusion launch FILE`: the whole vehicle as supervised processes, or one node here.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "command.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/security.hpp"
#include "fusion/runtime/supervisor.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

std::string selfExecutable() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find this program's path in /proc/self/exe");
  buf[n] = '\0';
  return buf;
}

struct LaunchArgs {
  std::string file;
  std::string node;
  bool rejoin = false;
  std::vector<std::string> sets;
  double duration_s = 0, idle_s = 0;
};

int run(const LaunchArgs& a) {
  rt::blockTerminationSignals();
  const rt::LaunchConfig cfg = rt::loadLaunchFile(a.file, a.sets);
  // One node (maybe on its own host, with only its own identity) checks its own credentials
  // when it creates its participant; the whole vehicle checks every node's first.
  if (!a.node.empty()) return rt::runNode(cfg, a.node, a.duration_s, a.idle_s, a.rejoin);
  if (auto issues = rt::checkSecurity(cfg); !issues.empty()) throw rt::LaunchError(issues);
  for (const auto& w : rt::securityWarnings(cfg))
    std::cerr << "warning: " << w << "\n";
  rt::LaunchOptions opt;
  opt.file = a.file;
  opt.sets = a.sets;
  opt.duration_s = a.duration_s;
  opt.idle_s = a.idle_s;
  opt.executable = selfExecutable();
  return rt::supervise(cfg, opt);
}

}  // namespace

Command addLaunch(CLI::App& parent) {
  auto a = std::make_shared<LaunchArgs>();
  CLI::App* app = parent.add_subcommand(
      "launch", "run a launch file: every node as its own process, or one node here");
  app->add_option("FILE", a->file, "the launch file")->required();
  CLI::Option* node = app->add_option(
      "--node", a->node, "run that one node in this process (how a vehicle is spread over hosts)");
  app->add_flag("--rejoin", a->rejoin,
                "the node joins a vehicle that is already running (after a crash): a local\n"
                "filter that cannot align at rest takes the master's fused state instead\n"
                "(ins_filter's rejoin_from_master). The supervisor passes it to every node it\n"
                "respawns")
      ->needs(node);
  addSets(*app, a->sets);
  app->add_option("--duration", a->duration_s,
                  "stop by itself after S seconds (default 0: run until a signal)")
      ->type_name("S")
      ->check(nonNegative());
  app->add_option("--idle", a->idle_s,
                  "each node finishes by itself once its components have written or received\n"
                  "no sample for S seconds after the first one: a replay or a simulation that\n"
                  "ran out of data ends the launch (heartbeats do not count; never while a\n"
                  "driver still streams, nor, for up to 60 s, while a reader has not\n"
                  "acknowledged every sample the node wrote). A node whose drivers have all\n"
                  "ended, whose inputs from other nodes have no writer any more and whose work\n"
                  "is all done finishes at once (after 0.2 s) instead of after S. Use with\n"
                  "--duration as the upper bound. Default 0: off (a node whose data is\n"
                  "through then says so once, after 5 s, and runs on until stopped)")
      ->type_name("S")
      ->check(nonNegative());
  app->footer(
      "Validates FILE, then runs it. Without --node it starts every node of the file as its own\n"
      "process on this machine and supervises them: SIGINT/SIGTERM stop all cleanly; a node\n"
      "that dies is reported, restarted if the file marks it `respawn: true`, otherwise the\n"
      "others are stopped and the exit code is 1. A run whose components end with lasting\n"
      "problems exits 3, one `problem:` line each. The DDS domain is the file's `domain`,\n"
      "unless FUSION_DOMAIN_ID is set.");
  return {app, [a] { return run(*a); }};
}

}  // namespace fusion::cli
