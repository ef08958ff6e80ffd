// `fusion security init FILE --out DIR`: the DDS-Security folder of a launch file.
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/security.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

struct Args {
  std::string file, out;
  int days = 3650;
  std::vector<std::string> sets;
};

int init(const Args& a) {
  rt::LaunchConfig cfg = rt::loadLaunchFile(a.file, a.sets);
  rt::SecurityInitOptions o;
  o.out_dir = std::filesystem::absolute(a.out).lexically_normal().string();
  o.days = a.days;
  rt::initSecurity(cfg, o, std::cout);
  if (!cfg.security.enabled) {
    std::cout << "note: " << cfg.file
              << " has no security block; add\n  security: {directory: " << o.out_dir
              << "}\nto run it secured\n";
    return 0;
  }
  if (std::filesystem::path(cfg.security.directory) != std::filesystem::path(o.out_dir))
    std::cout << "note: " << cfg.file << " names security.directory " << cfg.security.directory
              << "; this made " << o.out_dir << " (use --set security.directory=" << o.out_dir
              << ")\n";
  cfg.security.directory = o.out_dir;
  if (auto issues = rt::checkSecurity(cfg); !issues.empty()) throw rt::LaunchError(issues);
  std::cout << "OK: " << cfg.nodes.size() << " node identities in " << o.out_dir << "\n";
  return 0;
}

}  // namespace

Command addSecurity(CLI::App& parent) {
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("security", "DDS-Security credentials for a launch file");
  app->require_subcommand(1);
  CLI::App* in = app->add_subcommand(
      "init", "a CA, one identity per node, governance and permissions from its topic graph");
  in->add_option("FILE", a->file, "the launch file")->required();
  in->add_option("--out", a->out, "the security folder to make")->type_name("DIR")->required();
  in->add_option("--days", a->days,
                 "certificates and permissions are valid for N days (default 3650)")
      ->type_name("N")
      ->check(integerIn(1, 36500));
  addSets(*in, a->sets);
  in->footer(
      "Makes the DDS-Security folder of launch file FILE in DIR: a CA (EC P-256; kept when DIR\n"
      "already has one), one identity per node (certificate CN=<vehicle>.<node>, private key),\n"
      "the governance signed by the CA (no unauthenticated participant; read and write access\n"
      "control on every topic; each topic class protected as the file's security.protection\n"
      "says, default encrypt) and each node's permissions signed by the CA: it may publish\n"
      "exactly the topics its components publish (and their heartbeats) and subscribe to\n"
      "exactly what they subscribe to. Also an identity for `fusion topics/echo --launch FILE`\n"
      "that may subscribe to every topic and publish none. Uses the `openssl` command line\n"
      "(Debian package openssl). Re-run it after changing the file's components, topics or\n"
      "nodes: `fusion check` says when the folder no longer matches the file. Point the file\n"
      "at DIR with `security: {directory: DIR}` (relative to the file).");
  // `fusion security` alone has only its subcommand to run; main.cpp runs the deepest one.
  return {in, [a] { return init(*a); }};
}

}  // namespace fusion::cli
