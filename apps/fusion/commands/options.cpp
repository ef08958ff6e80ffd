// The options several commands share, and the one place the CLI reads the domain.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "command.hpp"
#include "fusion/runtime/domain.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/security.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

// The whole text as a finite number.
bool parseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(*v);
}

CLI::Validator numberCheck(const std::function<bool(double)>& ok, const std::string& rule) {
  return CLI::Validator(
      [ok, rule](std::string& s) {
        double v = 0;
        return parseNumber(s, &v) && ok(v) ? std::string()
                                           : "must be " + rule + ", got '" + s + "'";
      },
      "");
}

}  // namespace

CLI::Validator nonNegative() {
  return numberCheck([](double v) { return v >= 0; }, "a number >= 0");
}

CLI::Validator positive() {
  return numberCheck([](double v) { return v > 0; }, "a number > 0");
}

CLI::Validator integerIn(long lo, long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) {
        char* end = nullptr;
        errno = 0;
        const long v = s.empty() ? 0 : std::strtol(s.c_str(), &end, 10);
        return !s.empty() && *end == '\0' && errno == 0 && v >= lo && v <= hi
                   ? std::string()
                   : "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                         ", got '" + s + "'";
      },
      "");
}

std::vector<double> parseNumberList(const std::string& s) {
  std::vector<double> out;
  size_t from = 0;
  for (;;) {
    const size_t comma = s.find(',', from);
    double v = 0;
    if (!parseNumber(s.substr(from, comma - from), &v)) return {};
    out.push_back(v);
    if (comma == std::string::npos) return out;
    from = comma + 1;
  }
}

CLI::Validator numberList(size_t n, const std::string& what) {
  return CLI::Validator(
      [n, what](std::string& s) {
        return parseNumberList(s).size() == n ? std::string()
                                              : "needs " + what + ", got '" + s + "'";
      },
      "");
}

CLI::Validator existingDirectory() {
  return CLI::Validator(CLI::ExistingDirectory).description("");
}

CLI::Option* addSets(CLI::App& app, std::vector<std::string>& sets) {
  return app
      .add_option("--set", sets,
                  "KEY=VALUE: overrides a value of the launch file (a YAML value), e.g.\n"
                  "--set components.imu.parameters.rate_hz=200 --set domain=5; repeatable")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false)
      ->check(
          [](const std::string& s) {
            return s.find('=') == std::string::npos || s.front() == '='
                       ? std::string("needs KEY=VALUE, got '") + s + "'"
                       : std::string();
          },
          "");
}

CLI::Option* addDomain(CLI::App& app, std::optional<int>& domain) {
  return app
      .add_option("--domain", domain, "DDS domain (default: FUSION_DOMAIN_ID when set, else 0)")
      ->type_name("D")
      ->check(integerIn(0, rt::kMaxDomainId));
}

int resolveDomain(const std::optional<int>& domain) {
  if (domain) return *domain;
  try {
    return rt::domainFromEnvironment().value_or(0);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

void InspectTarget::addOptions(CLI::App& app) {
  CLI::Option* file = app.add_option(
      "--launch", launch,
      "listen with the domain and transport of that launch file and, when it has a\n"
      "`security:` block, the inspecting identity of its security folder (tools/inspect):\n"
      "a secured vehicle shows nothing to a participant without credentials");
  addDomain(app, domain);
  addSets(app, sets)->needs(file);
}

InspectTarget::Where InspectTarget::resolve() const {
  Where w;
  w.domain = resolveDomain(domain);
  if (launch.empty()) return w;
  const rt::LaunchConfig cfg = rt::loadLaunchFile(launch, sets);
  if (!domain) w.domain = cfg.domain;
  w.transport = cfg.transport;
  if (cfg.security.enabled)
    w.transport.security = rt::securityFiles(cfg.security.directory, "tools", "inspect");
  return w;
}

}  // namespace fusion::cli
