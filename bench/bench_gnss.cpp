// Cost of raw GNSS (core/gnss): a single-point solution of an 8-satellite epoch, and one tightly
// coupled epoch of 8 satellites (8 pseudoranges + 8 range rates into the 15 + 2 state filter,
// with one INS predict to keep the covariance from collapsing: subtract BM_InsPredictClock).
// Run: build/bin/bench_gnss --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "fusion/gnss/constellation.hpp"
#include "fusion/gnss/spp.hpp"
#include "fusion/gnss/tight_coupling.hpp"
#include "fusion/nav/wgs84.hpp"

namespace fn = fusion::nav;
namespace fg = fusion::gnss;

namespace {

const fn::wgs84::Geodetic kSite = fn::wgs84::fromDegrees(47, 8, 400);
const fn::InertialSample kA{fn::Vec3(0.01, -0.02, 0.05), fn::Vec3(0.3, 0.1, -9.8)};
const fn::InertialSample kB{fn::Vec3(0.011, -0.019, 0.051), fn::Vec3(0.31, 0.1, -9.79)};

fg::ConstellationConfig lowMask() {
  fg::ConstellationConfig c;
  c.elevation_mask_rad = 5.0 * fn::kDegToRad;  // 8 or more in view at this site and time
  return c;
}

struct Epoch {
  fg::ConstellationSim sky{lowMask()};
  fg::ObsEpoch obs;
  fg::SppConfig cfg;
  Epoch() {
    cfg.elevation_mask_rad = 5.0 * fn::kDegToRad;
    cfg.ionosphere = fg::IonosphereModel::kNone;
    cfg.troposphere = fg::TroposphereModel::kNone;
    obs = sky.measure(100.0, fn::wgs84::geodeticToEcef(kSite), Eigen::Vector3d(5, 3, 0), 8);
  }
};

fn::InsEkf make(bool clock) {
  fn::InsEkfConfig c;
  c.lever_arm_b = fn::Vec3(0.5, 0, -1.2);
  c.gate_probability = 1.0;  // measure the update itself, never a rejection
  fn::InsEkf f(c);
  f.initialize({kSite, fn::Vec3(10, 2, 0), fn::quaternionFromEuler({0.5, 0.01, 0.02})},
               fn::Vec3::Zero(), fn::Vec3::Zero());
  if (clock) f.setReceiverClock(3e4, 1.5, 30, 5, fn::ReceiverClockNoise{});
  return f;
}

void BM_Spp8(benchmark::State& st) {
  Epoch e;
  const Eigen::Vector3d seed = fn::wgs84::geodeticToEcef(kSite);
  for (auto _ : st)
    benchmark::DoNotOptimize(fg::solveSpp(e.obs, e.sky.navigation(), e.cfg, seed));
  st.counters["satellites"] = static_cast<double>(e.obs.sats.size());
}
BENCHMARK(BM_Spp8);

void BM_InsPredictClock(benchmark::State& st) {
  auto f = make(st.range(0) != 0);
  for (auto _ : st) {
    benchmark::DoNotOptimize(f.predict(kA, kB, 0.001));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_InsPredictClock)->Arg(0)->Arg(1);

void BM_TightlyCoupledEpoch8(benchmark::State& st) {
  Epoch e;
  const fg::SppSolution sol =
      fg::solveSpp(e.obs, e.sky.navigation(), e.cfg, fn::wgs84::geodeticToEcef(kSite));
  const auto obs = fg::observationsFromSpp(sol, 0.05);
  auto f = make(true);
  fg::TightCouplingConfig tc;
  tc.elevation_mask_rad = 5.0 * fn::kDegToRad;
  tc.clock_jump_sigmas = 1e12;  // the benchmark's state is not the receiver's: no jump logic
  for (auto _ : st) {
    benchmark::DoNotOptimize(fg::fuseRanges(f, obs, tc));
    f.predict(kA, kB, 0.001);
  }
  st.counters["satellites"] = static_cast<double>(obs.size());
}
BENCHMARK(BM_TightlyCoupledEpoch8);

}  // namespace

BENCHMARK_MAIN();
