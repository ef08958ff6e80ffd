// nav_now latency (a harness that prints figures; never a timed test): the default vehicle
// (demo.yaml's sensors, synchronizer, two locals, master) with its IMU at 1 kHz streaming at real
// time, plus a nav_now component, in one process and in three (sensors | locals + master |
// nav_now). A probe participant in this process reads every IMU sample and every nav_now state:
// latency = nav_now state received here - the IMU sample of the same stamp published by its
// driver (DDS source timestamp: the driver's write() on this host's clock).
//
//   bench_nav_now [--seconds S] [--rate-hz R] [--fusion PATH] [--live-clients]
//     S: measured data after the first nav_now state (default 30); R: IMU rate (default 1000).
//     --live-clients: instead, the one-process vehicle without and with a live_view (0, 1 and
//     5 clients subscribed to every channel, one of the 5 stalled: it never reads), each
//     client a node process (tests/live_view/load_client.mjs, its npm packages installed), with
//     the vehicle's CPU time (the launch and its node processes; the clients not counted).
// Targets: p99 <= 2 ms in one process, <= 5 ms across three.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fusion_msgsPubSubTypes.h"
#include "loopback_participant.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace fsys = std::filesystem;

namespace {

int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
int64_t ns(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<int64_t>(t.seconds()) * 1'000'000'000 + static_cast<int64_t>(t.nanosec());
}

// The probe: IMU publish times by stamp, nav_now latencies.
struct Probe : fdds::DataReaderListener {
  std::mutex mutex;
  std::map<int64_t, int64_t> imu_published;  // stamp -> driver's write time
  // States that came before their IMU sample (in one process the driver's write() delivers to
  // nav_now, and nav_now's state to us, before it sends the sample itself): stamp -> arrival.
  std::map<int64_t, int64_t> early_states;
  std::vector<double> latency_us;
  long states = 0, markers = 0, unmatched = 0;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::DataReader* imu_reader = nullptr;
  fdds::DataReader* now_reader = nullptr;

  Probe(int domain, const std::string& vehicle) {
    participant = fusion::bench::createLoopbackParticipant(domain);
    if (!participant) throw std::runtime_error("probe: no participant");
    fdds::TypeSupport imu_t(new fusion::msg::ImuPubSubType());
    fdds::TypeSupport nav_t(new fusion::msg::NavStatePubSubType());
    imu_t.register_type(participant);
    nav_t.register_type(participant);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // never slows a writer down
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 100;
    auto* ti =
        participant->create_topic(vehicle + "/imu", imu_t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* tn = participant->create_topic(vehicle + "/now/nav", nav_t.get_type_name(),
                                         fdds::TOPIC_QOS_DEFAULT);
    imu_reader = sub->create_datareader(ti, rq, this);
    now_reader = sub->create_datareader(tn, rq, this);
  }
  ~Probe() override {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    if (r == imu_reader) {
      fusion::msg::Imu m;
      while (r->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        if (info.valid_data) {
          std::lock_guard<std::mutex> lock(mutex);
          const int64_t stamp = m.header().stamp_ns(), written = ns(info.source_timestamp);
          const auto e = early_states.find(stamp);
          if (e != early_states.end()) {
            latency_us.push_back(static_cast<double>(e->second - written) * 1e-3);
            early_states.erase(early_states.begin(), std::next(e));
          } else {
            imu_published[stamp] = written;
          }
        }
      return;
    }
    fusion::msg::NavState m;
    while (r->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const int64_t now = realtimeNs();
      std::lock_guard<std::mutex> lock(mutex);
      if (m.status() != 0) {
        ++markers;
        continue;
      }
      ++states;
      const auto it = imu_published.find(m.header().stamp_ns());
      if (it == imu_published.end()) {
        early_states[m.header().stamp_ns()] = now;
        if (early_states.size() > 10000) {  // the probe lost those IMU samples (best effort)
          unmatched += static_cast<long>(early_states.size());
          early_states.clear();
        }
        continue;
      }
      latency_us.push_back(static_cast<double>(now - it->second) * 1e-3);
      imu_published.erase(imu_published.begin(), it);
    }
  }
};

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error("cannot read " + p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> a;
    for (const auto& s : argv)
      a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30, rate = 1000;
  std::string fusion = FUSION_CLI;
  bool live = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc)
      seconds = std::stod(argv[++i]);
    else if (a == "--rate-hz" && i + 1 < argc)
      rate = std::stod(argv[++i]);
    else if (a == "--fusion" && i + 1 < argc)
      fusion = argv[++i];
    else if (a == "--live-clients")
      live = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_nav_now [--seconds S] [--rate-hz R] [--fusion PATH] "
                   "[--live-clients]\n");
      return 2;
    }
  }
  const std::string src = FUSION_SOURCE_DIR;
  const fsys::path work =
      fsys::temp_directory_path() / ("bench-nav-now-" + std::to_string(getpid()));
  fsys::create_directories(work);
  // The default scenario with the IMU at `rate` (the first rate_hz after `imu:`), 10 s still.
  std::string scen = slurp(src + "/launch_configs/scenarios/ground_drive.yaml");
  scen = std::regex_replace(scen, std::regex("duration_s: 60\\}"), "duration_s: 10}",
                            std::regex_constants::format_first_only);
  const auto imu_at = scen.find("\nimu:");
  const auto rate_at = scen.find("rate_hz:", imu_at);
  const auto eol = scen.find('\n', rate_at);
  scen.replace(rate_at, eol - rate_at, "rate_hz: " + std::to_string(static_cast<int>(rate)));
  std::ofstream(work / "scenario.yaml") << scen;
  const std::string sc = (work / "scenario.yaml").string();
  const int domain = 150 + static_cast<int>(getpid() % 60);
  setenv("FUSION_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  setenv("FUSION_LOG_LEVEL", "warn", 1);
  const double duration = 10 + 8 + seconds;  // still (alignment) + the master's first states

  std::printf(
      "nav_now latency: IMU %.0f Hz at real time, driver write -> nav_now state received "
      "(same stamp), %.0f s measured after the first state\n",
      rate, seconds);
  std::printf("%-22s %8s %10s %10s %10s %10s %8s %8s\n", "layout", "states", "median_ms", "p90_ms",
              "p99_ms", "max_ms", "missed", "cpu_s");
  // Runs: {processes, live view (-1: none), clients}.
  struct Run {
    int processes, clients;
    bool live_view;
    std::string name;
  };
  std::vector<Run> runs = {{1, 0, false, "1 process"}, {3, 0, false, "3 processes"}};
  if (live)
    runs = {{1, 0, false, "no live_view"},
            {1, 0, true, "live_view, 0 clients"},
            {1, 1, true, "live_view, 1 client"},
            {1, 5, true, "5 clients, 1 stalled"}};
  const int port = 21000 + domain;
  for (const Run& run : runs) {
    const int processes = run.processes;
    std::ostringstream y;
    y << "vehicle: navnow\n"
      << "qos:\n  imu: {history_depth: 5000}\n  sync: {history_depth: 10000}\n"
      << "components:\n"
      << "  imu: {type: imu, parameters: {source: sim, scenario: " << sc << ", speed: 1}}\n"
      << "  mag: {type: magnetometer, parameters: {source: sim, scenario: " << sc
      << ", speed: 1, iron_bias_uT: [3.0, -2.0, 1.5], noise_std_uT: 0.35}}\n"
      << "  gnss: {type: gnss, parameters: {source: sim, scenario: " << sc << ", speed: 1}}\n"
      << "  sync: {type: synchronizer, parameters: {max_wait_ms: 1000}}\n"
      << "  local_gnss: {type: ins_filter, parameters: {aiding: gnss, beta: 0.5, lever_arm_m: "
         "[0.5, 0.0, -1.2], declination_deg: 2.8, alignment_s: 5}}\n"
      << "  local_mag: {type: ins_filter, parameters: {aiding: \"mag,nhc\", beta: 0.5, "
         "declination_deg: 2.8, alignment_s: 5}}\n"
      << "  master: {type: integration_filter, parameters: {locals: \"local_gnss,local_mag\", "
         "betas: [0.5, 0.5], mode: no_reset, rate_hz: 1}}\n"
      << "  now: {type: nav_now}\n";
    if (run.live_view) y << "  live: {type: live_view, parameters: {port: " << port << "}}\n";
    y << "nodes:\n";
    if (processes == 1)
      y << "  all: {components: [imu, mag, gnss, sync, local_gnss, local_mag, master, now"
        << (run.live_view ? ", live" : "") << "]}\n";
    else
      y << "  sensors: {components: [imu, mag, gnss, sync]}\n"
        << "  filters: {components: [local_gnss, local_mag, master]}\n"
        << "  now: {components: [now]}\n";
    const std::string tag = std::to_string(&run - runs.data());
    const std::string file = (work / ("run" + tag + ".yaml")).string();
    std::ofstream(file) << y.str();
    Probe probe(domain, "navnow");
    const pid_t pid =
        spawn({fusion, "launch", file, "--duration", std::to_string(static_cast<int>(duration))},
              (work / ("run" + tag + ".log")).string());
    std::vector<pid_t> clients;
    if (run.clients > 0) {
      std::this_thread::sleep_for(std::chrono::seconds(3));  // the server is up
      for (int c = 0; c < run.clients; ++c)
        clients.push_back(
            spawn({"/usr/bin/env", "node", src + "/tests/live_view/load_client.mjs",
                   "ws://127.0.0.1:" + std::to_string(port),
                   c == 0 && run.clients > 1 ? "stall" : "read"},
                  (work / ("run" + tag + "-client" + std::to_string(c) + ".log")).string()));
    }
    // Measure only after the first state (the output's warm-up: alignment, first fused one).
    bool measuring = false;
    std::size_t skip = 0;
    int status = 0;
    struct rusage usage {};
    while (wait4(pid, &status, WNOHANG, &usage) == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      std::lock_guard<std::mutex> lock(probe.mutex);
      if (!measuring && !probe.latency_us.empty()) {
        measuring = true;
        skip = probe.latency_us.size() + static_cast<std::size_t>(rate);  // and 1 s more
      }
    }
    std::vector<double> v;
    {
      std::lock_guard<std::mutex> lock(probe.mutex);
      if (probe.latency_us.size() > skip)
        v.assign(probe.latency_us.begin() + static_cast<long>(skip), probe.latency_us.end());
    }
    std::sort(v.begin(), v.end());
    auto q = [&](double p) {
      return v.empty() ? NAN
                       : v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))] * 1e-3;
    };
    for (const pid_t c : clients) {  // they end when the server closes; a stalled one may not
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      kill(c, SIGTERM);
      int cs = 0;
      waitpid(c, &cs, 0);
    }
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    std::printf("%-22s %8zu %10.3f %10.3f %10.3f %10.3f %8ld %8.2f\n", run.name.c_str(), v.size(),
                q(0.5), q(0.9), q(0.99), v.empty() ? NAN : v.back() * 1e-3, probe.unmatched, cpu);
    if (!WIFEXITED(status) || v.empty())
      std::printf("  (launch ended abnormally or no state measured: see %s)\n",
                  (work / ("run" + tag + ".log")).c_str());
  }
  return 0;
}
