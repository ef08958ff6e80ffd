// Synchronizer and replay figures (a harness that prints them; never a timed test):
//  1. the synchronizer core (WatermarkMerger + Aligner): throughput in samples/s and the latency
//     it adds (how long a sample waits in it, in arrival time) for a 1 kHz IMU, 50 Hz mag aligned
//     to the IMU and 10 Hz GNSS with 50 ms latency, delivered with random 0..5 ms delays;
//  2. replay of a 1 kHz IMU log through imu driver -> synchronizer -> recorder as fast as the
//     pipeline takes it, in one process: x real time.
// Usage: build/bin/bench_sync_replay [--seconds S]  (data length, default 300)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fusion/runtime/launch.hpp"
#include "fusion/runtime/node.hpp"
#include "fusion/sensorlog/csv.hpp"
#include "fusion/time/align.hpp"
#include "fusion/time/watermark_merge.hpp"

using Clock = std::chrono::steady_clock;
namespace ft = fusion::time;

namespace {

struct Arrival {
  int64_t arrive_ns, t_ns;
  int source;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

void benchCore(double seconds) {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int64_t> delay(0, 5'000'000);
  std::vector<Arrival> a;
  const int64_t end = static_cast<int64_t>(seconds * 1e9);
  for (int64_t t = 0; t <= end; t += 1'000'000)
    a.push_back({t + delay(rng), t, 0});
  for (int64_t t = 0; t <= end; t += 20'000'000)
    a.push_back({t + delay(rng), t, 1});
  for (int64_t t = 0; t <= end; t += 100'000'000)
    a.push_back({t + 50'000'000 + delay(rng), t, 2});
  std::sort(a.begin(), a.end(),
            [](const Arrival& x, const Arrival& y) { return x.arrive_ns < y.arrive_ns; });

  ft::MergeConfig mc;
  mc.reorder_window_ns = 10'000'000;
  mc.silence_timeout_ns = 1'000'000'000;
  ft::WatermarkMerger<int64_t> merger(mc);
  for (const char* s : {"imu", "mag", "gnss"})
    merger.addSource(s);
  ft::Aligner<int64_t> aligner(0, {1}, 200'000'000,
                               [](const int64_t& x, const int64_t& y, double f) {
                                 return x + static_cast<int64_t>(static_cast<double>(y - x) * f);
                               });
  std::vector<double> wait_ms[3];
  std::size_t out = 0;
  const auto t0 = Clock::now();
  for (const auto& s : a) {
    merger.push(s.source, s.t_ns, s.arrive_ns, s.arrive_ns);  // value: its arrival time
    for (auto& item : merger.release(s.arrive_ns))
      for (auto& o : aligner.push(item.t_ns, item.source, item.value)) {
        ++out;
        if (!o.interpolated)
          wait_ms[o.source].push_back(static_cast<double>(s.arrive_ns - o.value) * 1e-6);
      }
  }
  for (auto& item : merger.flush())
    out += aligner.push(item.t_ns, item.source, item.value).size();
  out += aligner.flush().size();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "synchronizer core: %zu samples in, %zu out (mag interpolated to the IMU) in %.3f s: "
      "%.2f M samples/s in\n",
      a.size(), out, wall, static_cast<double>(a.size()) / wall * 1e-6);
  const char* names[] = {"imu", "mag", "gnss"};
  for (int k = 0; k < 3; ++k)
    if (!wait_ms[k].empty())
      std::printf(
          "  added latency %-4s (arrival -> release): median %.2f ms, p99 %.2f ms, max %.2f ms\n",
          names[k], percentile(wait_ms[k], 0.5), percentile(wait_ms[k], 0.99),
          percentile(wait_ms[k], 1.0));
  std::printf(
      "  (the IMU waits for the GNSS watermark: 10 Hz + 50 ms latency bound it; the mag's own\n"
      "   samples are consumed by the alignment, its interpolations leave with the IMU's)\n");
}

// Lines of a growing file, reading only what was appended since the last call.
struct LineCounter {
  std::filesystem::path path;
  std::ifstream in;
  long lines = 0;
  long poll() {
    if (!in.is_open()) in.open(path);
    if (!in.is_open()) return 0;
    char buf[1 << 16];
    for (;;) {
      in.read(buf, sizeof buf);
      const auto got = in.gcount();
      lines += std::count(buf, buf + got, '\n');
      if (got < static_cast<std::streamsize>(sizeof buf)) break;
    }
    in.clear();  // at the end for now: more may come
    return lines;
  }
};

// qos: "" (the sensor role's reliable default) or per-topic overrides.
void benchReplay(double seconds, const std::string& qos, const char* what) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("fusion-bench-replay-" + std::to_string(getpid()));
  fs::create_directories(dir / "log");
  const long n = static_cast<long>(seconds * 1000) + 1;
  {
    fusion::sensorlog::CsvWriter w((dir / "log/imu.csv").string(),
                                   {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps", "accel_x_mps2",
                                    "accel_y_mps2", "accel_z_mps2", "temperature_c"});
    std::mt19937_64 rng(2);
    std::normal_distribution<double> nd(0, 1e-3);
    for (long k = 0; k < n; ++k)
      w.write(k * 1'000'000, {nd(rng), nd(rng), nd(rng), nd(rng), nd(rng), -9.81 + nd(rng), 25.0});
  }
  ::setenv("FUSION_DOMAIN_ID", "231", 0);
  ::setenv("FUSION_LOG_LEVEL", "warn", 0);
  const std::string yaml =
      "vehicle: bench\n" + qos +
      "components:\n"
      "  imu: {type: imu, heartbeat_period_s: 0, parameters: {source: replay, file: " +
      (dir / "log").string() +
      ", speed: 0, progress_period_s: 0}}\n"
      "  sync: {type: synchronizer, heartbeat_period_s: 0, parameters: {streams: imu, "
      "flow_control: true}}\n"
      "  rec: {type: recorder, heartbeat_period_s: 0, parameters: {record: sync, output_dir: " +
      dir.string() +
      ", run_name: run, flush_period_s: 0.02}}\n"
      "nodes:\n  all: {components: [imu, sync, rec]}\n";
  fusion::runtime::Node node(fusion::runtime::loadLaunchString(yaml, "bench.yaml"), "all");
  const auto t0 = Clock::now();
  node.start();
  // The IMU is the only stream, so each sample is released when it arrives; the recorder has
  // them all once the last one arrived (flushed every second, so poll the file).
  LineCounter counter{dir / "run/sync_imu.csv", {}, 0};
  while (counter.poll() < n + 1 && Clock::now() - t0 < std::chrono::seconds(600))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  node.stop();
  const long got = counter.poll() - 1;
  std::printf(
      "replay 1 kHz IMU log, %.0f s of data, imu -> synchronizer -> recorder in one process, %s: "
      "%ld of %ld samples recorded in %.2f s wall (incl. start): %.0f x real time\n",
      seconds, what, got, n, wall, seconds / wall);
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 300;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--seconds") seconds = std::stod(argv[i + 1]);
  benchCore(seconds);
  benchReplay(seconds, "", "reliable topics");
  // In one process Fast DDS delivers synchronously inside write(), so best-effort topics lose
  // nothing there and skip the reliability protocol (a heartbeat per intra-process sample).
  benchReplay(seconds, "qos: {imu: {reliability: best_effort}, sync: {reliability: best_effort}}\n",
              "best-effort topics");
  return 0;
}
