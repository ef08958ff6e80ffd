// `fusion echo TOPIC`: print the samples published on a topic, whatever its wire type.
#include <fmt/core.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>

#include "command.hpp"
#include "fusion/runtime/supervisor.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::cli {

namespace rt = fusion::runtime;

namespace {

struct Args {
  std::string topic;
  InspectTarget target;
  long count = 0;
  double duration_s = 0, wait_s = 5.0;
};

int run(const Args& a) {
  rt::blockTerminationSignals();
  // A ROS 2 name (/imu/data) is the DDS topic rt/imu/data, as ROS 2 maps it.
  const std::string topic = !a.topic.empty() && a.topic.front() == '/' ? "rt" + a.topic : a.topic;
  const auto where = a.target.resolve();
  rt::Participant p(where.domain, where.transport, "fusion-echo");
  std::mutex m;
  std::string type;
  p.onDiscovery([&](const rt::DiscoveredEndpoint& e) {
    std::lock_guard<std::mutex> lock(m);
    if (e.is_writer && e.alive && e.topic == topic && type.empty()) type = e.type_name;
  });
  const auto has_type = [&] {
    std::lock_guard<std::mutex> lock(m);
    return !type.empty();
  };
  if (!rt::waitFor(has_type, std::chrono::milliseconds(static_cast<long>(a.wait_s * 1000)))) {
    fmt::print(stderr, "fusion echo: no writer on topic '{}' on domain {} within {:.1f} s\n", topic,
               p.domain(), a.wait_s);
    return 1;
  }
  if (!rt::isWireType(type)) {
    fmt::print(stderr, "fusion echo: topic '{}' has type {}, which is not a fusion wire type\n",
               topic, type);
    return 1;
  }
  rt::QosSettings qos;  // best effort + volatile matches every writer
  qos.reliable = false;
  qos.history_depth = 100;
  std::atomic<long> printed{0};
  auto reader = p.createReader(topic, type, qos, [&](rt::SampleHandle s) {
    if (a.count > 0 && printed >= a.count) return;
    const std::string line = rt::formatSample(type, s.get());
    std::lock_guard<std::mutex> lock(m);
    fmt::print("{}\n", line);
    std::fflush(stdout);
    ++printed;
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (rt::waitTermination(0.05)) break;
    if (a.count > 0 && printed >= a.count) break;
    if (a.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >=
            a.duration_s)
      break;
  }
  reader.reset();
  return 0;
}

}  // namespace

Command addEcho(CLI::App& parent) {
  auto a = std::make_shared<Args>();
  CLI::App* app = parent.add_subcommand("echo", "print the samples published on a topic");
  app->add_option("TOPIC", a->topic,
                  "a DDS topic (demo/imu) or a ROS 2 name (/demo/odometry/filtered: the DDS\n"
                  "topic rt/demo/odometry/filtered)")
      ->required();
  app->add_option("--count", a->count, "stop after N samples (default 0: no limit)")
      ->type_name("N")
      ->check(integerIn(0, std::numeric_limits<long>::max()));
  app->add_option("--duration", a->duration_s, "stop after S seconds (default 0: no limit)")
      ->type_name("S")
      ->check(nonNegative());
  app->add_option("--wait", a->wait_s,
                  "wait up to S seconds for a writer on TOPIC (default 5); exit 1 if none")
      ->type_name("S")
      ->check(nonNegative());
  a->target.addOptions(*app);
  app->footer(
      "Learns TOPIC's type from discovery and prints each sample on one line until --count,\n"
      "--duration or SIGINT. Works for every wire type of fusion and the ROS 2 standard\n"
      "messages it speaks.");
  return {app, [a] { return run(*a); }};
}

}  // namespace fusion::cli
