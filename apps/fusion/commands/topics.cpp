// `fusion topics`: the topics seen on a DDS domain, with types and endpoint counts.
#include <fmt/core.h>

#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "command.hpp"
#include "fusion/runtime/supervisor.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

struct Args {
  InspectTarget target;
  double duration_s = 4.0;
};

struct TopicInfo {
  std::set<std::string> types;
  int writers = 0, readers = 0;
  int shared_memory = 0;  // endpoints of this host reached by shared memory (when it is on here)
};

int run(const Args& a) {
  rt::blockTerminationSignals();
  const auto where = a.target.resolve();
  std::mutex m;
  std::map<std::string, TopicInfo> topics;
  {
    rt::Participant p(where.domain, where.transport, "fusion-topics");
    p.onDiscovery([&](const rt::DiscoveredEndpoint& e) {
      std::lock_guard<std::mutex> lock(m);
      auto& t = topics[e.topic];
      t.types.insert(e.type_name);
      (e.is_writer ? t.writers : t.readers) += e.alive ? 1 : -1;
      if (e.sharedMemory()) t.shared_memory += e.alive ? 1 : -1;
    });
    rt::waitTermination(a.duration_s);
  }
  fmt::print("{:<40} {:<28} {:>7} {:>7} {:>7}\n", "topic", "type", "writers", "readers", "by shm");
  for (const auto& [name, t] : topics) {
    std::string types;
    for (const auto& ty : t.types)
      types += (types.empty() ? "" : ",") + ty;
    fmt::print("{:<40} {:<28} {:>7} {:>7} {:>7}\n", name, types, t.writers, t.readers,
               t.shared_memory);
  }
  if (topics.empty())
    fmt::print("(no topics seen on domain {} in {:.1f} s)\n", where.domain, a.duration_s);
  return 0;
}

}  // namespace

Command addTopics(CLI::App& parent) {
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand(
      "topics", "the topics seen on a DDS domain, with types and endpoint counts");
  app->add_option("--duration", a->duration_s,
                  "listen for S seconds (default 4: longer than Fast DDS's 3 s participant\n"
                  "re-announcement period, so a participant that missed the first\n"
                  "announcements is still seen)")
      ->type_name("S")
      ->check(positive());
  a->target.addOptions(*app);
  app->footer(
      "Listens to DDS discovery over the loopback transport and prints every topic with its\n"
      "type, its writer and reader counts, and how many of those are reached by shared memory\n"
      "(\"by shm\": the endpoints of this host, when shared memory is on at both ends; the\n"
      "others take UDP).");
  return {app, [a] { return run(*a); }};
}

}  // namespace fusion::cli
