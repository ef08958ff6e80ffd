// Cost of the INS EKF (core/nav/ins_ekf.hpp): predict (strapdown + 15-state covariance), an IMU
// interval through the time contract's timeline (whole, and split at a measurement's instant), and
// each update. Run: build/bin/bench_ins --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "fusion/nav/ins_ekf.hpp"
#include "fusion/nav/ins_timeline.hpp"

namespace fn = fusion::nav;

namespace {
fn::InsEkf make() {
  fn::InsEkfConfig c;
  c.noise.gyro_bias_sigma = 1e-5;
  c.noise.gyro_bias_tau_s = 300;
  c.lever_arm_b = fn::Vec3(0.5, 0, -1.2);
  c.gate_probability = 1.0;  // measure the update itself, never a rejection
  fn::InsEkf f(c);
  f.initialize({fn::wgs84::fromDegrees(47, 8, 400), fn::Vec3(10, 2, 0),
                fn::quaternionFromEuler({0.5, 0.01, 0.02})},
               fn::Vec3::Zero(), fn::Vec3::Zero());
  return f;
}
const fn::InertialSample kA{fn::Vec3(0.01, -0.02, 0.05), fn::Vec3(0.3, 0.1, -9.8)};
const fn::InertialSample kB{fn::Vec3(0.011, -0.019, 0.051), fn::Vec3(0.31, 0.1, -9.79)};

void BM_InsPredict(benchmark::State& st) {
  auto f = make();
  for (auto _ : st) {
    benchmark::DoNotOptimize(f.predict(kA, kB, 0.001));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_InsPredict);

// The time contract's cost (core/nav/ins_timeline.hpp): one IMU interval through the timeline,
// whole (what every IMU sample costs) and split at a measurement's instant (what every aiding
// sample adds: one partial propagation).
// Arg 0: whole; arg 1: split 0.37 ms before the end.
void BM_InsTimelineInterval(benchmark::State& st) {
  auto f = make();
  fn::InsTimeline tl;
  int64_t t = 0;
  tl.start(t, kA);
  for (auto _ : st) {
    t += 1'000'000;
    tl.pushImu(t, (t / 1'000'000) % 2 ? kB : kA);
    if (st.range(0)) benchmark::DoNotOptimize(tl.propagate(f, t - 370'000));
    benchmark::DoNotOptimize(tl.propagate(f, t));
  }
}
BENCHMARK(BM_InsTimelineInterval)->Arg(0)->Arg(1);

void BM_InsGnssPosition(benchmark::State& st) {
  auto f = make();
  const fn::Mat3 R = fn::Mat3::Identity();
  for (auto _ : st) {
    const auto pos = f.state().pos;
    benchmark::DoNotOptimize(f.updatePosition(pos, R));
    f.predict(kA, kB, 0.001);  // keep the covariance from collapsing
  }
}
BENCHMARK(BM_InsGnssPosition);

void BM_InsGnssVelocity(benchmark::State& st) {
  auto f = make();
  const fn::Mat3 R = fn::Mat3::Identity() * 0.01;
  for (auto _ : st) {
    const auto v = f.state().v_n;
    benchmark::DoNotOptimize(f.updateVelocity(v, R));
    f.predict(kA, kB, 0.001);
  }
}
BENCHMARK(BM_InsGnssVelocity);

void BM_InsHeading(benchmark::State& st) {
  auto f = make();
  for (auto _ : st) {
    benchmark::DoNotOptimize(f.updateHeading(0.5, 1e-3));
    f.predict(kA, kB, 0.001);
  }
}
BENCHMARK(BM_InsHeading);

void BM_InsNonHolonomic(benchmark::State& st) {
  auto f = make();
  for (auto _ : st) {
    benchmark::DoNotOptimize(f.updateNonHolonomic(0.1));
    f.predict(kA, kB, 0.001);
  }
}
BENCHMARK(BM_InsNonHolonomic);
}  // namespace

BENCHMARK_MAIN();
