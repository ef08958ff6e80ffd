// The AHRS core (core/nav/ahrs.hpp) per sample on x-io's recording (IMU 100 Hz; the magnetometer
// update on the rows where its value changes, as the replay driver's skip_repeated does), side
// by side with the seed compass's maths (two complementary-filtered tilt angles per IMU sample,
// a tilt-compensated heading per magnetometer sample) on the same rows.
//   build/bin/bench_ahrs --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fusion/estimation/digital_filters.hpp"
#include "fusion/nav/ahrs.hpp"
#include "fusion/nav/compass.hpp"

namespace {

using fusion::nav::Vec3;

struct Row {
  int64_t t_ns;
  Vec3 w, f, m;
  bool new_mag;
};

const std::vector<Row>& rows() {
  static const std::vector<Row> r = [] {
    std::vector<Row> out;
    std::ifstream in(std::string(FUSION_TEST_DATA_DIR) + "/fusion_ahrs_xio/sensor_data.csv");
    std::string line;
    std::getline(in, line);
    constexpr double kD = M_PI / 180, kG = 9.80665;
    Vec3 last(NAN, NAN, NAN);
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string c;
      std::vector<double> v;
      while (std::getline(ss, c, ','))
        v.push_back(std::stod(c));
      Row row{std::llround(v[0] * 1e9), Vec3(v[1] * kD, -v[2] * kD, -v[3] * kD),
              Vec3(v[4] * kG, -v[5] * kG, -v[6] * kG), Vec3(v[7], -v[8], -v[9]), false};
      row.new_mag = row.m != last;
      last = row.m;
      out.push_back(row);
    }
    return out;
  }();
  return r;
}

// One recording row per iteration; the recording repeats with time running on.
template <class F>
void runRows(benchmark::State& state, F&& step) {
  const auto& r = rows();
  const int64_t span = r.back().t_ns + 10'000'000;
  std::size_t i = 0;
  int64_t offset = 0;
  for (auto _ : state) {
    const Row& row = r[i];
    step(row, row.t_ns + offset);
    if (++i == r.size()) {
      i = 0;
      offset += span;
    }
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_AhrsSample(benchmark::State& state) {
  fusion::nav::Ahrs ahrs;
  runRows(state, [&](const Row& row, int64_t t) {
    ahrs.updateImu(t, row.w, row.f);
    if (row.new_mag) ahrs.updateMag(t, row.m);
    benchmark::DoNotOptimize(ahrs.state().q_nb);
  });
}
BENCHMARK(BM_AhrsSample);

void BM_AhrsSampleSixAxis(benchmark::State& state) {
  fusion::nav::AhrsConfig c;
  c.use_magnetometer = false;
  fusion::nav::Ahrs ahrs(c);
  runRows(state, [&](const Row& row, int64_t t) {
    ahrs.updateImu(t, row.w, row.f);
    benchmark::DoNotOptimize(ahrs.state().q_nb);
  });
}
BENCHMARK(BM_AhrsSampleSixAxis);

// The seed compass component's per-sample maths (components/compass/compass.cpp).
void BM_SeedCompassSample(benchmark::State& state) {
  fusion::estimation::TiltComplementaryFilter roll, pitch;
  int64_t last = 0;
  runRows(state, [&](const Row& row, int64_t t) {
    fusion::nav::Tilt acc;
    const bool level =
        fusion::nav::tiltFromAccelerometer(row.f, acc, 1.0) == fusion::estimation::Status::kOk;
    const double dt = last ? static_cast<double>(t - last) * 1e-9 : 0.0;
    last = t;
    const double ph = roll.value(), th = pitch.value();
    const double rr =
        row.w.x() + (row.w.y() * std::sin(ph) + row.w.z() * std::cos(ph)) * std::tan(th);
    const double pr = row.w.y() * std::cos(ph) - row.w.z() * std::sin(ph);
    if (level) {
      roll.update(rr, ph + std::remainder(acc.roll_rad - ph, 2 * M_PI), dt);
      pitch.update(pr, acc.pitch_rad, dt);
    }
    if (row.new_mag) {
      fusion::nav::CompassSolution cs;
      fusion::nav::headingFromTilt({roll.value(), pitch.value()}, row.m, 0.0, cs);
      benchmark::DoNotOptimize(cs.heading_rad);
    }
    benchmark::DoNotOptimize(roll.value());
  });
}
BENCHMARK(BM_SeedCompassSample);

}  // namespace

BENCHMARK_MAIN();
