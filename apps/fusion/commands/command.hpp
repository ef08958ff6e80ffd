#pragma once
// One `fusion` command: its file declares the subcommand, each option once with its type, range
// and help (CLI11 prints the help from these declarations), and returns how to run it once the
// command line parsed. main.cpp only registers the commands and turns errors into exit codes.
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fusion/runtime/participant.hpp"

namespace fusion::cli {

/// Runs a parsed command; returns the exit code (0, or rt::kExitProblems: 3).
using Run = std::function<int()>;

struct Command {
  CLI::App* app = nullptr;
  Run run;
};

// A usage error found after parsing (an option that needs a value of another, say): exit 2 with
// the command's name and a pointer to its --help, as for CLI11's own parse errors.
struct UsageError : CLI::ParseError {
  explicit UsageError(const std::string& what)
      : CLI::ParseError("UsageError", what, CLI::ExitCodes::ValidationError) {}
};

// Validators with the project's messages ("must be a number >= 0, got 'abc'"): checked on the
// text before CLI11 converts it, and no clutter in the help's type column.
CLI::Validator nonNegative();
CLI::Validator positive();
CLI::Validator integerIn(long lo, long hi);
CLI::Validator existingDirectory();
// A list of n comma-separated numbers (`what` names them in the message: "X,Y,Z (m, body)").
CLI::Validator numberList(size_t n, const std::string& what);
// The numbers of a list numberList() accepted.
std::vector<double> parseNumberList(const std::string& s);

// --set KEY=VALUE (repeatable): a value of the launch file overridden.
CLI::Option* addSets(CLI::App& app, std::vector<std::string>& sets);
// --domain D, checked to be a DDS domain (0..232).
CLI::Option* addDomain(CLI::App& app, std::optional<int>& domain);
// The domain of an inspecting command: --domain, else FUSION_DOMAIN_ID, else 0.
int resolveDomain(const std::optional<int>& domain);

// Where the inspecting commands (topics, echo) listen: --launch FILE [--set ...] (its domain,
// transport and, for a secured vehicle, the inspecting identity of its security folder), else
// loopback on --domain / FUSION_DOMAIN_ID / 0.
struct InspectTarget {
  std::optional<int> domain;
  std::string launch;
  std::vector<std::string> sets;
  void addOptions(CLI::App& app);
  struct Where {
    int domain = 0;
    fusion::runtime::TransportConfig transport;
  };
  Where resolve() const;
};

Command addLaunch(CLI::App& parent);
Command addCheck(CLI::App& parent);
Command addComponents(CLI::App& parent);
Command addSecurity(CLI::App& parent);
Command addTopics(CLI::App& parent);
Command addEcho(CLI::App& parent);
Command addEvaluate(CLI::App& parent);
Command addCalibrate(CLI::App& parent);
Command addAllan(CLI::App& parent);
Command addTiming(CLI::App& parent);
Command addReport(CLI::App& parent);
Command addSmooth(CLI::App& parent);
Command addMcap(CLI::App& parent);
Command addConvert(CLI::App& parent);

}  // namespace fusion::cli
