// fusion — run and inspect fusion vehicles. `fusion --help`, `fusion COMMAND --help`.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "calibrate.hpp"
#include "evaluate.hpp"
#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/schema.hpp"
#include "fusion/runtime/security.hpp"
#include "fusion/runtime/supervisor.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "report.hpp"
#include "smooth.hpp"

namespace rt = fusion::runtime;

namespace {

const char* kUsage = R"(usage: fusion COMMAND [ARGS]

commands:
  launch FILE [--node NAME [--rejoin]] [--set KEY=VALUE]... [--duration S] [--idle S]
                        run a launch file: every node as its own process, or one node here
  check FILE [--set KEY=VALUE]...
                        validate a launch file and print the effective configuration
  components [TYPE [--markdown]]
                        the component types, or one type's parameters and topics (--markdown:
                        as the reference tables of its README)
  security init FILE --out DIR [--days N] [--set KEY=VALUE]...
                        DDS-Security credentials for a launch file: CA, one identity per
                        node, governance and permissions from its topic graph
  topics [--domain D] [--duration S] [--launch FILE]
                        the topics seen on a DDS domain, with types and endpoint counts
  echo TOPIC [--domain D] [--count N] [--duration S] [--wait S] [--launch FILE]
                        print the samples published on a topic
  evaluate RUN_DIR [--skip S] [--truth FILE [--align FROM,TO] [--body-align]]
                   [--reference FIXES.csv [--lever-arm X,Y,Z]]
                        every estimator against the truth (simulated run) or reference fixes
  calibrate gyro|accel|mag LOG --out FILE [--temperature] [--field-ut B]
                        a calibration file the drivers read (calibration_file)
  allan LOG --out FILE  noise parameters of a static IMU log, by Allan variance
  timing LOG [--imu FILE] [--gnss FILE]
                        a GNSS receiver's velocity lag and the IMU's time offset, from a drive
  report RUN_DIR [--out DIR]
                        plots (PNG) and an HTML page of a recorded run (needs gnuplot)
  smooth RUN_DIR        RTS smoothing of the recorded forward passes (nav_*_smoothed.csv)

Run `fusion COMMAND --help` for the details of one command. Exit codes: 0 success, 1 a node
or the command failed at run time, 2 bad usage or an invalid launch file, 3 the run finished
but a problem lasted to its end (a filter never aligned, a local never fused, an output file
left empty: one `problem:` line each), or `evaluate` found an estimator with no epochs.
)";

const std::map<std::string, std::string> kHelp = {
    {"launch", R"(usage: fusion launch FILE [--node NAME] [--set KEY=VALUE]... [--duration S]
                   [--idle S] [--rejoin]

Validates FILE, then runs it.
  without --node   starts every node of the file as its own process on this machine and
                   supervises them: SIGINT/SIGTERM stop all cleanly; a node that dies is
                   reported, restarted if the file marks it `respawn: true`, otherwise the
                   others are stopped and the exit code is 1. A run whose components
                   end with lasting problems exits 3, one `problem:` line each.
  --node NAME      runs that one node in this process (how a vehicle is spread over hosts).
  --rejoin         with --node: the node joins a vehicle that is already running (after a
                   crash): a local filter that cannot align at rest takes the master's
                   fused state instead (ins_filter's rejoin_from_master). The supervisor
                   passes it to every node it respawns.
  --set K=V        overrides a value of the file (YAML value), e.g.
                   --set components.imu.parameters.rate_hz=200 --set domain=5
  --duration S     stop by itself after S seconds (default: run until a signal).
  --idle S         each node finishes by itself once its components have written or
                   received no sample for S seconds after the first one: a replay or a
                   simulation that ran out of data ends the launch (heartbeats do not
                   count; never while a driver still streams, nor, for up to 60 s, while
                   a reader has not acknowledged every sample the node wrote). A node
                   whose drivers have all ended, whose inputs from other nodes have no
                   writer any more and whose work is all done finishes at once (after
                   0.2 s) instead of after S. Use with --duration as the upper bound.
                   Default 0: off.
The DDS domain is the file's `domain`, unless FUSION_DOMAIN_ID is set.
)"},
    {"calibrate", R"(usage: fusion calibrate gyro|accel|mag LOG --out FILE [--temperature]
                        [--reference-c T] [--field-ut B]

Least-squares calibration from a sensor-log folder LOG (docs/formats/sensor-log.md,
"Calibration input"), written as the driver's calibration block plus a `report` with the
standard deviation of every parameter and the residuals. Give FILE to the driver as
`calibration_file`.
  gyro, accel    LOG/imu.csv (the driver's output with no calibration) and LOG/table.csv
                 (t_ns,end_ns,x,y,z: the true rate in rad/s or specific force in m/s^2, sensor
                 frame, per window): truth = S raw - bias over every sample in a window.
  --temperature  also the temperature coefficient a_T (LOG/imu.csv needs temperature_c, and
                 the log a sweep of at least 1 degC), around --reference-c (default 25).
  mag            LOG/mag.csv turned through many orientations: ellipsoid fit (hard and soft
                 iron) onto |B| = --field-ut (default: the samples' mean magnitude).
Refuses, saying what is missing: a log too short, an axis the manoeuvre did not excite, a
temperature that did not vary, orientations that do not cover the sphere.
)"},
    {"smooth", R"(usage: fusion smooth RUN_DIR

Rauch-Tung-Striebel smoothing (post-processing) of every ins_filter of the run that recorded its
forward pass (parameter smoother_file: RUN_DIR/smoother_<name>.bin): the smoothed estimates, with
their covariance, at the filter's output times go to RUN_DIR/nav_<name>_smoothed.csv, so that
`fusion evaluate` and `fusion report` show them beside the real-time ones.
)"},
    {"report", R"(usage: fusion report RUN_DIR [--out DIR]

Draws a recorded run with gnuplot (Debian package gnuplot-nox) into DIR (default
RUN_DIR/report): trajectory.png (every estimator against the truth), errors_<estimator>.png
(N, E, D and heading errors inside the estimator's own 3-sigma band; simulated runs),
nis_<estimator>.png (NIS of every update against the chi-square 95 % bounds of its degrees of
freedom), health.png (status of every component over time), and report.html showing them with
the accuracy table of `fusion evaluate`. The data behind each plot is in DIR/data, the gnuplot
script in DIR/report.gp.
)"},
    {"timing", R"(usage: fusion timing LOG [--imu FILE] [--gnss FILE]

Measures, on a sensor-log folder LOG of a vehicle that drives and turns (a run recorded with the
imu and gnss topics), what the filter needs to know about time and no datasheet states
(core/nav/gnss_timing.hpp):
  - how much the GNSS receiver's velocity lags its own positions (a velocity filter inside the
    receiver): the velocity stamped t + lag against the differences of the positions around t;
    compensate with the ins_filter's gnss_velocity_delay_s;
  - how late the IMU's stamps are against the positions: the course change between fixes
    against the gyro integrated about the vertical (the mean specific force's direction, so no
    mounting is needed); compensate with the imu driver's time_offset_s (or the gnss driver's).
Prints each with the residual before and after the shift, the gyro's bias and scale about the
vertical, and the settings to make. Reads LOG/imu.csv and LOG/gnss.csv unless --imu/--gnss name
other files of LOG. Exit 3 when either lag cannot be determined (too few moving fixes, no turns,
the best shift at the edge of +-0.4 s), with the reason.
)"},
    {"allan", R"(usage: fusion allan LOG --out FILE

Allan deviation of every axis of a static IMU log (LOG/imu.csv, minutes to hours at rest),
written to LOG/allan.csv, and the noise fit (white noise N + Gauss-Markov bias sigma, tau; and
the datasheet bias instability B = min / 0.664) written to FILE as the ins_filter's noise
parameters (the largest axis of each sensor).
)"},
    {"evaluate", R"(usage: fusion evaluate RUN_DIR [--skip S]

Compares every nav_<estimator>.csv of a recorded simulated run with its truth.csv: horizontal,
vertical, velocity, attitude and heading RMSE, the mean 9-dof NEES (position, velocity,
attitude) and the share of epochs inside its 95 % chi-square interval, the aiding updates
accepted and rejected, and the CPU time of each estimator per second of data. --skip S leaves
out the first S seconds of each estimator (default 0). Prints the table and writes it to
RUN_DIR/evaluation.txt. Every attitude estimator (heading_<name>.csv: the ahrs, the compass)
gets a second table: roll, pitch, heading and rotation-angle RMSE, the share of headings within
5 deg, and the heading and tilt NEES against the sigmas it published.
  --reference F   a replayed run without truth: the horizontal position of every estimator at
                  the GNSS antenna against the fixes in RUN_DIR/F (e.g. the untouched RTK
                  stream), the estimate interpolated at each fix's time: overall while the
                  filter had GNSS, and the drift at the last withheld fix of every gap longer
                  than 5 s in RUN_DIR/gnss.csv (the fixes the filter was given, with the
                  injected outages). The antenna: the estimator's lever_arm_m in the run's
                  launch.yaml (master, nav_now: their first local's), or
  --lever-arm X,Y,Z  (m, body frame) for every estimator.
  --truth FILE    score against FILE instead of RUN_DIR/truth.csv (any run, replayed ones too):
                  a geodetic truth with truth.csv's columns, or a local reference trajectory
                  (t_ns, x_m, y_m, z_m, qw, qx, qy, qz: the body in a world frame of its own,
                  e.g. motion capture; its body frame taken as the estimator's unless
                  --body-align; velocity by central differences). A local reference's world frame is aligned to each
                  estimator's NED: rotation the mean of C_nb(estimate) C_wb(reference)', offset
                  the mean position difference, over
  --align FROM,TO  seconds after the first epoch they share (default 0,10); the alignment and
                  its residuals are printed per estimator. Errors inside the window are small by
                  construction: score after it with --skip.
  --body-align    a local reference's body frame is not the estimator's (a motion-capture rigid
                  body): also estimate the constant rotation between them, from the relative
                  rotations of epochs apart over the whole run (which the world frame does not
                  touch; the two angles of one motion must agree, outliers are dropped), then
                  the world rotation over the window; both printed. The run must rotate the body
                  about more than one axis; under 30 deg of rotation in all it warns.
)"},
    {"check", R"(usage: fusion check FILE [--set KEY=VALUE]...

Validates FILE against the registered component schemas and, when it has a `security:` block,
its security folder (files present, certificates valid and signed by its CA, keys matching,
signatures verified, one identity per node and none for a node the file lacks, permissions
granting every topic each node uses), and prints the effective configuration: nodes,
components, every parameter (* = set in the file), every topic with its resolved name, type and
QoS. All problems are reported at once, as FILE:LINE:COL: KEY: RULE. Exit code 0 when valid,
2 otherwise.
)"},
    {"components", R"(usage: fusion components [TYPE [--markdown]]

Without TYPE: every registered component type with its summary. With TYPE: its parameters
(type, default, bounds, unit, description) and topics (role, direction, type, default topic,
QoS role). --markdown prints them as the Markdown tables of the reference part of the type's
README (components/TYPE/README.md; test_component_readmes keeps the two in sync).
)"},
    {"topics", R"(usage: fusion topics [--domain D] [--duration S] [--launch FILE]

Listens to DDS discovery on domain D (default: FUSION_DOMAIN_ID or 0) for S seconds
(default 4: longer than Fast DDS's 3 s participant re-announcement period, so a participant
that missed the first announcements is still seen) over the loopback transport and prints
every topic with its type, its writer and reader counts, and how many of those are reached by
shared memory ("by shm": the endpoints of this host, when shared memory is on at both ends;
the others take UDP).
--launch FILE [--set KEY=VALUE]...: the domain and transport of that launch file and, when it
has a `security:` block, the inspecting identity of its security folder (tools/inspect): a
secured vehicle shows nothing to a participant without credentials.
)"},
    {"echo", R"(usage: fusion echo TOPIC [--domain D] [--count N] [--duration S] [--wait S]
                  [--launch FILE]

Waits up to --wait seconds (default 5) for a writer on TOPIC (e.g. demo/imu), learns its type
from discovery, and prints each sample on one line until N samples (default: no limit), S
seconds (default: no limit) or SIGINT. Works for every wire type of fusion and the ROS 2
standard messages it speaks; a ROS 2 name (/demo/odometry/filtered) is its DDS topic
(rt/demo/odometry/filtered).
--launch FILE: as for `fusion topics` (credentials of a secured vehicle).
)"},
    {"security", R"(usage: fusion security init FILE --out DIR [--days N] [--set KEY=VALUE]...

Makes the DDS-Security folder of launch file FILE in DIR: a CA (EC P-256; kept when DIR
already has one), one identity per node (certificate CN=<vehicle>.<node>, private key), the
governance signed by the CA (no unauthenticated participant; read and write access control on
every topic; each topic class protected as the file's security.protection says, default
encrypt) and each node's permissions signed by the CA: it may publish exactly the topics its
components publish (and their heartbeats) and subscribe to exactly what they subscribe to. Also
an identity for `fusion topics/echo --launch FILE` that may subscribe to every topic and publish
none. Certificates and permissions are valid for N days (default 3650). Uses the `openssl`
command line (Debian package openssl). Re-run it after changing the file's components, topics
or nodes: `fusion check` says when the folder no longer matches the file.
Point the file at DIR with `security: {directory: DIR}` (relative to the file).
)"},

};

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::vector<std::string> sets;
  bool help = false;
};

Args parse(int argc, char** argv, int first, const std::set<std::string>& with_value) {
  Args a;
  for (int i = first; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (s == "--set") {
      if (i + 1 >= argc) throw std::invalid_argument("--set needs KEY=VALUE");
      a.sets.push_back(argv[++i]);
    } else if (s == "--temperature" && with_value.count("temperature")) {
      a.options["temperature"] = "1";  // the flags without a value
    } else if (s == "--rejoin" && with_value.count("rejoin")) {
      a.options["rejoin"] = "1";
    } else if (s == "--body-align" && with_value.count("body-align")) {
      a.options["body-align"] = "1";
    } else if (s == "--markdown" && with_value.count("markdown")) {
      a.options["markdown"] = "1";
    } else if (s.rfind("--", 0) == 0) {
      const std::string key = s.substr(2);
      if (!with_value.count(key)) throw std::invalid_argument("unknown option " + s);
      if (i + 1 >= argc) throw std::invalid_argument(s + " needs a value");
      a.options[key] = argv[++i];
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

double number(const Args& a, const std::string& key, double def) {
  auto it = a.options.find(key);
  if (it == a.options.end()) return def;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (*end != '\0' || !(v >= 0))
    throw std::invalid_argument("--" + key + " must be a non-negative number (got " + it->second +
                                ")");
  return v;
}

int defaultDomain(const Args& a) {
  if (a.options.count("domain")) return static_cast<int>(number(a, "domain", 0));
  if (const char* env = std::getenv("FUSION_DOMAIN_ID")) return std::atoi(env);
  return 0;
}

std::string selfExecutable() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find this program's path in /proc/self/exe");
  buf[n] = '\0';
  return buf;
}

// Waits for SIGINT/SIGTERM (blocked beforehand) up to `seconds`; true if a signal came.
bool waitSignal(double seconds) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  timespec ts{static_cast<time_t>(seconds),
              static_cast<long>((seconds - static_cast<long>(seconds)) * 1e9)};
  return sigtimedwait(&set, nullptr, &ts) > 0;
}

int cmdLaunch(const Args& a) {
  if (a.positional.size() != 1) throw std::invalid_argument("launch needs exactly one FILE");
  rt::blockTerminationSignals();
  const rt::LaunchConfig cfg = rt::loadLaunchFile(a.positional[0], a.sets);
  const double duration = number(a, "duration", 0);
  const double idle = number(a, "idle", 0);
  // One node (maybe on its own host, with only its own identity) checks its own credentials
  // when it creates its participant; the whole vehicle checks every node's first.
  if (a.options.count("node"))
    return rt::runNode(cfg, a.options.at("node"), duration, idle, a.options.count("rejoin") > 0);
  if (a.options.count("rejoin"))
    throw std::invalid_argument(
        "--rejoin applies to one node (--node NAME): the supervisor passes "
        "it to the nodes it respawns");
  if (auto issues = rt::checkSecurity(cfg); !issues.empty()) throw rt::LaunchError(issues);
  for (const auto& w : rt::securityWarnings(cfg))
    std::cerr << "warning: " << w << "\n";
  rt::LaunchOptions opt;
  opt.file = a.positional[0];
  opt.sets = a.sets;
  opt.duration_s = duration;
  opt.idle_s = idle;
  opt.executable = selfExecutable();
  return rt::supervise(cfg, opt);
}

int cmdCheck(const Args& a) {
  if (a.positional.size() != 1) throw std::invalid_argument("check needs exactly one FILE");
  const rt::LaunchConfig cfg = rt::loadLaunchFile(a.positional[0], a.sets);
  if (auto issues = rt::checkSecurity(cfg); !issues.empty()) throw rt::LaunchError(issues);
  for (const auto& w : rt::securityWarnings(cfg))
    std::cerr << "warning: " << w << "\n";
  std::cout << cfg.describe() << "OK: " << cfg.components.size() << " component(s) in "
            << cfg.nodes.size() << " node(s)\n";
  return 0;
}

int cmdComponents(const Args& a) {
  const auto& reg = rt::ComponentRegistry::instance();
  if (a.positional.empty()) {
    for (const auto& t : reg.types())
      std::printf("%-24s %s\n", t.c_str(), reg.find(t)->summary.c_str());
    return 0;
  }
  const rt::ComponentSpec* s = reg.find(a.positional[0]);
  if (!s) {
    std::string known;
    for (const auto& t : reg.types())
      known += " " + t;
    throw std::invalid_argument("unknown component type '" + a.positional[0] + "' (known:" + known +
                                ")");
  }
  if (a.options.count("markdown")) {
    std::fputs(rt::describeMarkdown(*s).c_str(), stdout);
    return 0;
  }
  std::printf("%s — %s\n\nparameters:\n", s->type.c_str(), s->summary.c_str());
  for (const auto& p : s->params) {
    const std::string range = rt::formatParamRange(p);
    std::printf("  %-24s %-14s default %-18s %-22s %-8s %s\n", p.name.c_str(), rt::toString(p.type),
                p.required ? "(required)" : rt::formatParamValue(p.default_value).c_str(),
                range.c_str(), p.unit.c_str(), p.description.c_str());
  }
  std::printf("\ntopics:\n");
  for (const auto& t : s->topics) {
    const bool ros2 = rt::isRos2Type(t.type_name);
    const std::string topic = rt::topicPattern(t.type_name, t.default_topic);
    std::printf("  %-12s %-9s %-28s %-30s qos %-8s %s\n", t.role.c_str(),
                t.direction == rt::Direction::kPublish ? "publish" : "subscribe",
                t.type_name.c_str(), topic.c_str(), ros2 ? "ros2" : rt::toString(t.qos),
                t.description.c_str());
  }
  std::printf("  %-12s %-9s %-28s <vehicle>/%-20s qos %-8s %s\n", "heartbeat", "publish",
              rt::WireTraits<fusion::msg::Heartbeat>::name, "{instance}/heartbeat", "health",
              "liveness, health status and counters (every heartbeat_period_s)");
  return 0;
}

int cmdSecurity(const Args& a) {
  if (a.positional.size() != 2 || a.positional[0] != "init" || !a.options.count("out"))
    throw std::invalid_argument("security needs: init FILE --out DIR");
  rt::LaunchConfig cfg = rt::loadLaunchFile(a.positional[1], a.sets);
  rt::SecurityInitOptions o;
  o.out_dir = std::filesystem::absolute(a.options.at("out")).lexically_normal().string();
  o.days = static_cast<int>(number(a, "days", 3650));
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

// Domain and transport for the inspecting commands: --launch FILE (with its inspecting identity
// when the vehicle is secured), else loopback on --domain / FUSION_DOMAIN_ID.
struct Where {
  int domain = 0;
  rt::TransportConfig transport;
};
Where inspectFrom(const Args& a) {
  Where w;
  w.domain = defaultDomain(a);
  if (!a.options.count("launch")) return w;
  const rt::LaunchConfig cfg = rt::loadLaunchFile(a.options.at("launch"), a.sets);
  if (!a.options.count("domain")) w.domain = cfg.domain;
  w.transport = cfg.transport;
  if (cfg.security.enabled)
    w.transport.security = rt::securityFiles(cfg.security.directory, "tools", "inspect");
  return w;
}

struct TopicInfo {
  std::set<std::string> types;
  int writers = 0, readers = 0;
  int shared_memory = 0;  // endpoints of this host reached by shared memory (when it is on here)
};

int cmdTopics(const Args& a) {
  rt::blockTerminationSignals();
  const double duration = number(a, "duration", 4.0);
  const Where where = inspectFrom(a);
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
    waitSignal(duration);
  }
  std::printf("%-40s %-28s %7s %7s %7s\n", "topic", "type", "writers", "readers", "by shm");
  for (const auto& [name, t] : topics) {
    std::string types;
    for (const auto& ty : t.types)
      types += (types.empty() ? "" : ",") + ty;
    std::printf("%-40s %-28s %7d %7d %7d\n", name.c_str(), types.c_str(), t.writers, t.readers,
                t.shared_memory);
  }
  if (topics.empty())
    std::printf("(no topics seen on domain %d in %.1f s)\n", where.domain, duration);
  return 0;
}

int cmdEcho(const Args& a) {
  if (a.positional.size() != 1) throw std::invalid_argument("echo needs exactly one TOPIC");
  rt::blockTerminationSignals();
  // A ROS 2 name (/imu/data) is the DDS topic rt/imu/data, as ROS 2 maps it.
  const std::string topic = !a.positional[0].empty() && a.positional[0][0] == '/'
                                ? "rt" + a.positional[0]
                                : a.positional[0];
  const double wait = number(a, "wait", 5.0), duration = number(a, "duration", 0);
  const long count = static_cast<long>(number(a, "count", 0));
  const Where where = inspectFrom(a);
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
  if (!rt::waitFor(has_type, std::chrono::milliseconds(static_cast<long>(wait * 1000)))) {
    std::fprintf(stderr, "fusion echo: no writer on topic '%s' on domain %d within %.1f s\n",
                 topic.c_str(), p.domain(), wait);
    return 1;
  }
  if (!rt::isWireType(type)) {
    std::fprintf(stderr, "fusion echo: topic '%s' has type %s, which is not a fusion wire type\n",
                 topic.c_str(), type.c_str());
    return 1;
  }
  rt::QosSettings qos;  // best effort + volatile matches every writer
  qos.reliable = false;
  qos.history_depth = 100;
  std::atomic<long> printed{0};
  auto reader = p.createReader(topic, type, qos, [&](rt::SampleHandle s) {
    if (count > 0 && printed >= count) return;
    const std::string line = rt::formatSample(type, s.get());
    std::lock_guard<std::mutex> lock(m);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    ++printed;
  });
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    if (waitSignal(0.05)) break;
    if (count > 0 && printed >= count) break;
    if (duration > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= duration)
      break;
  }
  reader.reset();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string cmd = argv[1];
  const std::map<std::string, std::set<std::string>> options = {
      {"launch", {"node", "duration", "idle", "rejoin"}},
      {"check", {}},
      {"components", {"markdown"}},
      {"security", {"out", "days"}},
      {"topics", {"domain", "duration", "launch"}},
      {"echo", {"domain", "count", "duration", "wait", "launch"}},
      {"evaluate", {"skip", "reference", "lever-arm", "truth", "align", "body-align"}},
      {"calibrate", {"out", "temperature", "reference-c", "field-ut"}},
      {"allan", {"out"}},
      {"timing", {"imu", "gnss"}},
      {"report", {"out"}},
      {"smooth", {}}};
  auto it = options.find(cmd);
  if (it == options.end()) {
    std::fprintf(stderr, "fusion: unknown command '%s'\n\n%s", cmd.c_str(), kUsage);
    return 2;
  }
  try {
    const Args a = parse(argc, argv, 2, it->second);
    if (a.help) {
      std::fputs(kHelp.at(cmd).c_str(), stdout);
      return 0;
    }
    if (!a.sets.empty() && cmd != "launch" && cmd != "check" && cmd != "security" &&
        !a.options.count("launch"))
      throw std::invalid_argument(
          "--set only applies to a launch file (launch, check, security, "
          "--launch FILE)");
    if (cmd == "launch") return cmdLaunch(a);
    if (cmd == "check") return cmdCheck(a);
    if (cmd == "components") return cmdComponents(a);
    if (cmd == "topics") return cmdTopics(a);
    if (cmd == "security") return cmdSecurity(a);
    if (cmd == "calibrate") {
      if (a.positional.size() != 2 || !a.options.count("out"))
        throw std::invalid_argument("calibrate needs gyro|accel|mag, LOG and --out FILE");
      fusion::app::CalibrateOptions o;
      o.kind = a.positional[0];
      o.log_dir = a.positional[1];
      o.out = a.options.at("out");
      o.temperature = a.options.count("temperature") > 0;
      o.reference_temperature_c = number(a, "reference-c", 25.0);
      o.field_uT = number(a, "field-ut", 0.0);
      std::fputs(fusion::app::calibrate(o).c_str(), stdout);
      return 0;
    }
    if (cmd == "timing") {
      if (a.positional.size() != 1) throw std::invalid_argument("timing needs one LOG folder");
      bool ok = false;
      std::fputs(fusion::app::timing(
                     a.positional[0], a.options.count("imu") ? a.options.at("imu") : "imu.csv",
                     a.options.count("gnss") ? a.options.at("gnss") : "gnss.csv", &ok)
                     .c_str(),
                 stdout);
      return ok ? 0 : 3;
    }
    if (cmd == "smooth") {
      if (a.positional.size() != 1) throw std::invalid_argument("smooth needs one RUN_DIR");
      std::fputs(fusion::app::smoothRun(a.positional[0]).c_str(), stdout);
      return 0;
    }
    if (cmd == "report") {
      if (a.positional.size() != 1) throw std::invalid_argument("report needs one RUN_DIR");
      const auto r =
          fusion::app::report(a.positional[0], a.options.count("out") ? a.options.at("out") : "");
      std::fputs(fusion::app::formatReport(r).c_str(), stdout);
      return 0;
    }
    if (cmd == "allan") {
      if (a.positional.size() != 1 || !a.options.count("out"))
        throw std::invalid_argument("allan needs LOG and --out FILE");
      std::fputs(fusion::app::allan(a.positional[0], a.options.at("out")).c_str(), stdout);
      return 0;
    }
    if (cmd == "evaluate") {
      if (a.positional.size() != 1) throw std::invalid_argument("needs one RUN_DIR");
      if (a.options.count("reference")) {
        std::vector<double> lever;
        if (a.options.count("lever-arm")) {
          std::string v = a.options.at("lever-arm");
          std::replace(v.begin(), v.end(), ',', ' ');
          std::istringstream ls(v);
          double x = 0;
          while (ls >> x)
            lever.push_back(x);
          if (lever.size() != 3 || !ls.eof())
            throw std::invalid_argument("--lever-arm needs x,y,z in m (body frame), got '" +
                                        a.options.at("lever-arm") + "'");
        }
        std::fputs(fusion::app::evaluateAgainstFixes(
                       a.positional[0], a.options.at("reference"), "gnss.csv",
                       a.options.count("lever-arm") ? &lever : nullptr)
                       .c_str(),
                   stdout);
        return 0;
      }
      fusion::app::TruthSource ts;
      if (a.options.count("truth")) ts.file = a.options.at("truth");
      ts.body_align = a.options.count("body-align") > 0;
      if (ts.body_align && ts.file.empty())
        throw std::invalid_argument("--body-align needs --truth FILE");
      if (a.options.count("align")) {
        if (ts.file.empty()) throw std::invalid_argument("--align needs --truth FILE");
        std::string v = a.options.at("align");
        std::replace(v.begin(), v.end(), ',', ' ');
        std::istringstream ls(v);
        if (!(ls >> ts.align_from_s >> ts.align_to_s) || !ls.eof() ||
            !(ts.align_to_s > ts.align_from_s) || ts.align_from_s < 0)
          throw std::invalid_argument("--align needs FROM,TO in s with 0 <= FROM < TO, got '" +
                                      a.options.at("align") + "'");
      }
      std::vector<std::string> empty;
      std::fputs(fusion::app::evaluateRun(
                     a.positional[0],
                     a.options.count("skip") ? std::stod(a.options.at("skip")) : 0.0, &empty, ts)
                     .c_str(),
                 stdout);
      for (const auto& n : empty)
        std::fprintf(stderr,
                     "problem: estimator %s has no epoch to score (nav_%s.csv empty, or no row "
                     "inside the truth's span after --skip)\n",
                     n.c_str(), n.c_str());
      return empty.empty() ? 0 : rt::kExitProblems;
    }
    return cmdEcho(a);
  } catch (const rt::LaunchError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "fusion %s: %s\n\n%s", cmd.c_str(), e.what(), kHelp.at(cmd).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fusion %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
}
