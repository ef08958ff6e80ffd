// fusion — run and inspect fusion vehicles. `fusion --help`, `fusion COMMAND --help`.
// Each command is one file under commands/ that declares its options (the help is generated
// from them); this file registers them and turns what they throw into the exit codes.
#include <fmt/core.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands/command.hpp"
#include "fusion/runtime/launch.hpp"

namespace cli = fusion::cli;
namespace rt = fusion::runtime;

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 success, 1 a node or the command failed at run time, 2 bad usage or an\n"
    "invalid launch file, 3 the run finished but a problem lasted to its end (a filter never\n"
    "aligned, a local never fused, an output file left empty: one `problem:` line each), or\n"
    "`evaluate` found an estimator with no epochs.";

// The full name of a (sub)command for messages: "fusion security init".
std::string fullName(const CLI::App* app) {
  std::string name = app->get_name();
  for (const CLI::App* p = app->get_parent(); p; p = p->get_parent())
    name = p->get_name() + " " + name;
  return name;
}

// The help of a (sub)command, its usage line with the full name.
std::string helpOf(const CLI::App* app) {
  return app->get_parent() ? app->help(fullName(app->get_parent())) : app->help();
}

bool isCommand(const CLI::App& root, const std::string& name) {
  for (const CLI::App* c : root.get_subcommands([](const CLI::App*) { return true; }))
    if (c->check_name(name)) return true;
  return false;
}

// The deepest command the command line chose.
CLI::App* chosen(CLI::App& root) {
  CLI::App* app = &root;
  for (;;) {
    const auto subs = app->get_subcommands();
    if (subs.empty()) return app;
    app = subs.front();
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App root("fusion: run and inspect fusion vehicles", "fusion");
  // Set before the commands are added: each copies its parent's formatter.
  auto look = std::make_shared<CLI::Formatter>();
  look->label("Usage", "usage");
  look->column_width(30);
  root.formatter(look);
  root.require_subcommand(1);
  root.fallthrough(false);
  root.footer(std::string("Run `fusion COMMAND --help` for the options of one command.\n") +
              kExitCodes);
  std::map<const CLI::App*, cli::Run> runs;
  for (auto add : {cli::addLaunch, cli::addCheck, cli::addComponents, cli::addSecurity,
                   cli::addTopics, cli::addEcho, cli::addEvaluate, cli::addCalibrate, cli::addAllan,
                   cli::addTiming, cli::addReport, cli::addSmooth, cli::addMcap, cli::addConvert}) {
    cli::Command c = add(root);
    runs[c.app] = std::move(c.run);
  }
  // A positional's name says what it is (FILE, RUN_DIR): no type beside it.
  std::vector<CLI::App*> apps = {&root};
  for (size_t i = 0; i < apps.size(); ++i) {
    for (CLI::Option* o :
         apps[i]->get_options([](const CLI::Option* op) { return op->get_positional(); }))
      o->type_name("");
    for (CLI::App* sub : apps[i]->get_subcommands([](CLI::App*) { return true; }))
      apps.push_back(sub);
  }
  if (argc < 2) {
    fmt::print(stderr, "{}", root.help());
    return 2;
  }
  if (const std::string first = argv[1];
      first.rfind('-', 0) != 0 && first != "help" && !isCommand(root, first)) {
    fmt::print(stderr, "fusion: unknown command '{}'\n\n{}", first, root.help());
    return 2;
  }
  if (std::string(argv[1]) == "help") {
    fmt::print("{}", root.help());
    return 0;
  }
  CLI::App* app = &root;
  try {
    root.parse(argc, argv);
    app = chosen(root);
    return runs.at(app)();
  } catch (const CLI::CallForHelp&) {
    fmt::print("{}", helpOf(chosen(root)));
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    fmt::print("{}", root.help("", CLI::AppFormatMode::All));
    return 0;
  } catch (const CLI::ParseError& e) {
    app = chosen(root);
    fmt::print(stderr, "{}: {}\nRun `{} --help` for its options.\n", fullName(app), e.what(),
               fullName(app));
    return 2;
  } catch (const rt::LaunchError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "{}: {}\nRun `{} --help` for its options.\n", fullName(app), e.what(),
               fullName(app));
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", fullName(app), e.what());
    return 1;
  }
}
