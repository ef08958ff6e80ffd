// Latency of one component-to-component hop (Publisher::publish -> the subscriber's callback on
// its strand), in one process and across two, printed beside raw Fast DDS DataWriter::write ->
// DataReaderListener::on_data_available (take) measured in the same run, with the same message
// (fusion::msg::Imu, ~250 bytes serialized), the same transport (shared memory + UDP on
// 127.0.0.1) and the same QoS (reliable, keep last 100, volatile). One-way latency from the
// sample's stamp (CLOCK_MONOTONIC, shared by processes on one host) to the receiving callback.
//
//   bench_hop_latency [--samples N] [--rate-hz R]      (defaults 5000 at 1000 Hz per case)
// Targets: ours / raw <= 1.2 at the median and <= 1.5 at p99. A harness that prints figures,
// not a test: these machines are shared and noisy.
// Then the cost of DDS-Security on the same hop across two processes, in alternating blocks:
// unsecured; authenticated and access-controlled in clear; every message encrypted (rtps:
// encrypt, the default); every message signed; each sample encrypted per topic (protection and
// discovery: encrypt, rtps none). Each a launch file with a `security:` block and credentials
// made by runtime::initSecurity (the code of `fusion security init`; needs the openssl command).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/component.hpp"
#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"
#include "fusion/runtime/security.hpp"
#include "fusion_msgsPubSubTypes.h"
#include "loopback_participant.hpp"

namespace fdds = eprosima::fastdds::dds;
namespace rt = fusion::runtime;

namespace {

int64_t monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---- latency record, shared by every receiver of this process ----
std::mutex g_mutex;
std::vector<double> g_latency_us;
std::atomic<long> g_received{0};
void record(int64_t stamp_ns) {
  const double us = static_cast<double>(monotonicNs() - stamp_ns) / 1000.0;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_latency_us.push_back(us);
  ++g_received;
}

struct Stats {
  double median = 0, p90 = 0, p99 = 0;
  std::size_t n = 0;
};
Stats stats(std::vector<double> v, std::size_t warmup) {
  Stats s;
  if (v.size() <= warmup) return s;
  v.erase(v.begin(), v.begin() + static_cast<long>(warmup));
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  };
  s.median = q(0.5);
  s.p90 = q(0.9);
  s.p99 = q(0.99);
  s.n = v.size();
  return s;
}

// ---- raw Fast DDS: the same transport as the runtime's default, set up by hand ----
struct RawEndpoints : fdds::DataReaderListener {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::Topic* topic = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;

  explicit RawEndpoints(int domain) {
    participant = fusion::bench::createLoopbackParticipant(domain);
    fdds::TypeSupport ts(new fusion::msg::ImuPubSubType());
    ts.register_type(participant);
    topic = participant->create_topic("bench/raw", ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  template <typename Q>
  static void qos(Q& q) {
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 100;
  }
  void makeWriter() {
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    qos(q);
    writer = pub->create_datawriter(topic, q);
  }
  void makeReader() {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    qos(q);
    reader = sub->create_datareader(topic, q, this);
  }
  void on_data_available(fdds::DataReader* r) override {
    fusion::msg::Imu m;
    fdds::SampleInfo info;
    while (r->take_next_sample(&m, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data) record(m.header().stamp_ns());
  }
  ~RawEndpoints() override {
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

// ---- ours: two components ----
class Pinger : public rt::Component {
 public:
  static rt::ComponentSpec describe() {
    rt::ComponentSpec s;
    s.summary = "benchmark source";
    s.params = {rt::ParamSpec::Double("rate_hz", 1000).range(1, 100000)};
    s.topics = {{"out", rt::Direction::kPublish, rt::WireTraits<fusion::msg::Imu>::name, "bench",
                 rt::QosRole::kSensor, ""}};
    return s;
  }
  void configure() override {
    out_ = advertise<fusion::msg::Imu>("out");
    every(1.0 / params().getDouble("rate_hz"), [this] {
      if (out_.matched() == 0) return;  // as the raw writer: start once matched
      msg_.header().stamp_ns(monotonicNs());
      out_.publish(msg_);
    });
  }

 private:
  fusion::msg::Imu msg_;
  rt::Publisher<fusion::msg::Imu> out_;
};
class Sink : public rt::Component {
 public:
  static rt::ComponentSpec describe() {
    rt::ComponentSpec s;
    s.summary = "benchmark sink";
    s.topics = {{"in", rt::Direction::kSubscribe, rt::WireTraits<fusion::msg::Imu>::name, "bench",
                 rt::QosRole::kSensor, ""}};
    return s;
  }
  void configure() override {
    subscribe<fusion::msg::Imu>("in",
                                [](const fusion::msg::Imu& m) { record(m.header().stamp_ns()); });
  }
};

}  // namespace

FUSION_REGISTER_COMPONENT("bench_pinger", Pinger)
FUSION_REGISTER_COMPONENT("bench_sink", Sink)

namespace {

std::string yaml(int domain, double rate, bool pinger, bool sink) {
  std::string y = "vehicle: bench\ndomain: " + std::to_string(domain) + "\ncomponents:\n";
  std::string list;
  if (pinger) {
    y += "  ping: {type: bench_pinger, parameters: {rate_hz: " + std::to_string(rate) +
         "}, heartbeat_period_s: 0}\n";
    list += "ping";
  }
  if (sink) {
    y += "  sink: {type: bench_sink, heartbeat_period_s: 0}\n";
    list += std::string(list.empty() ? "" : ", ") + "sink";
  }
  return y + "nodes:\n  n: {components: [" + list + "]}\n";
}

// The same hop as a launch file of two nodes (p: the pinger, s: the sink), secured (unless `rtps`
// is empty) with `rtps` for whole messages and `topic` for discovery and every topic class.
std::string twoNodes(int domain, double rate, const std::string& sec_dir, const std::string& rtps,
                     const std::string& topic) {
  std::string y = "vehicle: bench\ndomain: " + std::to_string(domain) + "\n";
  if (!rtps.empty())
    y += "security:\n  directory: " + sec_dir + "\n  rtps: " + rtps + "\n  discovery: " + topic +
         "\n  protection: {sensor: " + topic + ", estimate: " + topic + ", command: " + topic +
         ", health: " + topic + "}\n";
  return y +
         "components:\n  ping: {type: bench_pinger, parameters: {rate_hz: " + std::to_string(rate) +
         "}, heartbeat_period_s: 0}\n  sink: {type: bench_sink, heartbeat_period_s: 0}\n"
         "nodes:\n  p: {components: [ping]}\n  s: {components: [sink]}\n";
}

bool waitReceived(long n, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (g_received < n) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void resetRecord() {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_latency_us.clear();
  g_received = 0;
}

void printStats(const Stats& s) {
  std::printf("%.3f %.3f %.3f %zu\n", s.median, s.p90, s.p99, s.n);
}

// Child: receive `total` samples (raw reader or our sink), print stats, exit.
int child(const std::string& kind, int domain, long total, long warmup) {
  if (kind == "raw") {
    RawEndpoints raw(domain);
    raw.makeReader();
    waitReceived(total, 60);
    raw.reader->set_listener(nullptr);
  } else if (kind.rfind("file:", 0) == 0) {  // node s of a two-node launch file
    rt::Node node(rt::loadLaunchFile(kind.substr(5)), "s");
    node.start();
    waitReceived(total, 60);
    node.stop();
  } else {
    rt::Node node(rt::loadLaunchString(yaml(domain, 1, false, true), "bench"), "n");
    node.start();
    waitReceived(total, 60);
    node.stop();
  }
  std::lock_guard<std::mutex> lock(g_mutex);
  printStats(stats(g_latency_us, static_cast<std::size_t>(warmup)));
  return 0;
}

// Raw writer in this process at `rate`, until `total` arrived here or in the child.
void rawWrite(RawEndpoints& raw, double rate, long total, const std::function<bool()>& done) {
  eprosima::fastdds::dds::PublicationMatchedStatus st{};
  while (raw.writer->get_publication_matched_status(st), st.current_count == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  fusion::msg::Imu m;
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = std::chrono::steady_clock::now();
  for (long i = 0; i < total * 2 && !done(); ++i) {
    m.header().stamp_ns(monotonicNs());
    m.header().seq(static_cast<uint64_t>(i));
    raw.writer->write(&m);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
}

struct ChildProc {
  pid_t pid;
  int out_fd;
};
ChildProc spawnChild(const char* self, const std::string& kind, int domain, long total,
                     long warmup) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe");
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    const std::string d = std::to_string(domain), t = std::to_string(total),
                      w = std::to_string(warmup);
    execl(self, self, "--child", kind.c_str(), d.c_str(), t.c_str(), w.c_str(), nullptr);
    _exit(127);
  }
  close(fds[1]);
  return {pid, fds[0]};
}
Stats readChild(ChildProc c) {
  char buf[256] = {};
  std::string text;
  ssize_t n;
  while ((n = read(c.out_fd, buf, sizeof buf - 1)) > 0)
    text.append(buf, static_cast<std::size_t>(n));
  close(c.out_fd);
  waitpid(c.pid, nullptr, 0);
  Stats s;
  std::sscanf(text.c_str(), "%lf %lf %lf %zu", &s.median, &s.p90, &s.p99, &s.n);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "--child")
    return child(argv[2], std::atoi(argv[3]), std::atol(argv[4]), std::atol(argv[5]));
  long samples = 5000;
  double rate = 1000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--samples")
      samples = std::atol(argv[i + 1]);
    else if (std::string(argv[i]) == "--rate-hz")
      rate = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_hop_latency [--samples N] [--rate-hz R]\n");
      return 2;
    }
  }
  const int domain = 200 + getpid() % 30;
  std::printf(
      "one hop, fusion::msg::Imu, reliable keep-last 100, shm + udp 127.0.0.1, %ld samples per "
      "case at %.0f Hz in 5 alternating blocks (100 warm-up each), domain %d\n"
      "(two processes: the mean over the blocks of each block's quantile)\n\n",
      samples, rate, domain);

  // In one process: raw and ours alternate in blocks, pooled, so that the machine's slow
  // changes of load fall on both alike.
  Stats raw_in, ours_in, raw_x, ours_x;
  {
    const int blocks = 5;
    const long per_block = samples / blocks, block_warmup = 100;
    std::vector<double> raw_all, ours_all;
    auto pool = [&](std::vector<double>& into) {
      std::lock_guard<std::mutex> lock(g_mutex);
      into.insert(into.end(),
                  g_latency_us.begin() +
                      std::min<long>(block_warmup, static_cast<long>(g_latency_us.size())),
                  g_latency_us.end());
    };
    for (int b = 0; b < blocks; ++b) {
      resetRecord();
      {
        RawEndpoints raw(domain);
        raw.makeReader();
        raw.makeWriter();
        const long n = per_block + block_warmup;
        rawWrite(raw, rate, n, [&] { return g_received >= n; });
        waitReceived(n, 30);
        raw.reader->set_listener(nullptr);
      }
      pool(raw_all);
      resetRecord();
      {
        rt::Node node(rt::loadLaunchString(yaml(domain, rate, true, true), "bench"), "n");
        node.start();
        waitReceived(per_block + block_warmup, 60);
        node.stop();
      }
      pool(ours_all);
    }
    raw_in = stats(raw_all, 0);
    ours_in = stats(ours_all, 0);
  }
  // Across two processes: the receiver is a child process; alternating blocks again.
  {
    const int blocks = 5;
    const long per_block = samples / blocks, block_warmup = 100, n = per_block + block_warmup;
    double raw_med = 0, raw_p90 = 0, raw_p99 = 0, ours_med = 0, ours_p90 = 0, ours_p99 = 0;
    std::size_t raw_n = 0, ours_n = 0;
    for (int b = 0; b < blocks; ++b) {
      {
        RawEndpoints raw(domain);
        raw.makeWriter();
        ChildProc c = spawnChild(argv[0], "raw", domain, n, block_warmup);
        std::atomic<bool> child_done{false};
        Stats st;
        std::thread waiter([&] {
          st = readChild(c);
          child_done = true;
        });
        rawWrite(raw, rate, n, [&] { return child_done.load(); });
        waiter.join();
        raw_med += st.median / blocks;
        raw_p90 += st.p90 / blocks;
        raw_p99 += st.p99 / blocks;
        raw_n += st.n;
      }
      {
        ChildProc c = spawnChild(argv[0], "ours", domain, n, block_warmup);
        rt::Node node(rt::loadLaunchString(yaml(domain, rate, true, false), "bench"), "n");
        node.start();
        const Stats st = readChild(c);
        node.stop();
        ours_med += st.median / blocks;
        ours_p90 += st.p90 / blocks;
        ours_p99 += st.p99 / blocks;
        ours_n += st.n;
      }
    }
    // The child reports quantiles of its block; these are their means over the blocks.
    raw_x = {raw_med, raw_p90, raw_p99, raw_n};
    ours_x = {ours_med, ours_p90, ours_p99, ours_n};
  }
  auto row = [](const char* name, const Stats& s) {
    std::printf("%-34s %9.1f %9.1f %9.1f %7zu\n", name, s.median, s.p90, s.p99, s.n);
  };
  std::printf("%-34s %9s %9s %9s %7s\n", "latency, us", "median", "p90", "p99", "n");
  row("raw Fast DDS, one process", raw_in);
  row("fusion component hop, one process", ours_in);
  row("raw Fast DDS, two processes", raw_x);
  row("fusion component hop, two procs", ours_x);
  std::printf("\nratio ours/raw        median   p99   (targets <= 1.2, <= 1.5)\n");
  std::printf("  one process         %6.2f %6.2f\n", ours_in.median / raw_in.median,
              ours_in.p99 / raw_in.p99);
  std::printf("  two processes       %6.2f %6.2f\n", ours_x.median / raw_x.median,
              ours_x.p99 / raw_x.p99);

  // DDS-Security: the component hop across two processes, unsecured and secured three ways.
  const std::string dir = "/tmp/fusion-bench-security-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  struct Kind {
    std::string name, rtps, topic;
  };
  const std::vector<Kind> kinds = {{"unsecured", "", ""},
                                   {"auth + access control, clear", "none", "none"},
                                   {"rtps: encrypt (the default)", "encrypt", "none"},
                                   {"rtps: sign", "sign", "none"},
                                   {"per topic: encrypt", "none", "encrypt"}};
  std::vector<std::string> files;
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const std::string file = dir + "/" + std::to_string(k) + ".yaml";
    const std::string creds = dir + "/" + std::to_string(k);
    std::ofstream(file) << twoNodes(domain, rate, creds, kinds[k].rtps, kinds[k].topic);
    if (!kinds[k].rtps.empty()) {
      std::ostringstream quiet;
      rt::initSecurity(rt::loadLaunchFile(file), {creds, 30}, quiet);
    }
    files.push_back(file);
  }
  const int blocks = 5;
  const long per_block = samples / blocks, block_warmup = 100, n = per_block + block_warmup;
  std::vector<Stats> sec(kinds.size());
  for (int b = 0; b < blocks; ++b)
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      ChildProc c = spawnChild(argv[0], "file:" + files[k], domain, n, block_warmup);
      rt::Node node(rt::loadLaunchFile(files[k]), "p");
      node.start();
      const Stats st = readChild(c);
      node.stop();
      sec[k].median += st.median / blocks;
      sec[k].p90 += st.p90 / blocks;
      sec[k].p99 += st.p99 / blocks;
      sec[k].n += st.n;
    }
  std::filesystem::remove_all(dir);
  std::printf("\nDDS-Security, component hop across two processes (means over %d blocks)\n",
              blocks);
  std::printf("%-34s %9s %9s %9s %7s %13s\n", "latency, us", "median", "p90", "p99", "n",
              "x unsecured");
  for (std::size_t k = 0; k < kinds.size(); ++k)
    std::printf("%-34s %9.1f %9.1f %9.1f %7zu %6.2f %6.2f\n", kinds[k].name.c_str(), sec[k].median,
                sec[k].p90, sec[k].p99, sec[k].n, sec[k].median / sec[0].median,
                sec[k].p99 / sec[0].p99);
  return 0;
}
