// Cost of the Kalman filter's hot path on fixed-size types: the covariance prediction
// P = Phi P Phi' + Qd for 15 and 16 states (the INS error state, with and without a clock or
// scale state), and a 3-measurement Joseph-form update (a GNSS position fix).
// Targets on the project's 2-core machine: 16-state predict <= 1 us, update <= 2 us.
#include <benchmark/benchmark.h>

#include <random>

#include "fusion/estimation/kalman.hpp"

using namespace fusion::estimation;

namespace {

template <int N>
Mat<N, N> randomSpd(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Mat<N, N> A;
  for (int i = 0; i < N * N; ++i)
    A(i / N, i % N) = g(rng);
  return A * A.transpose() + Mat<N, N>::Identity() * N;
}

template <int N>
Mat<N, N> transition(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 0.01);
  Mat<N, N> Phi = Mat<N, N>::Identity();
  for (int i = 0; i < N * N; ++i)
    Phi(i / N, i % N) += g(rng);
  return Phi;
}

template <int N>
void BM_PredictCovariance(benchmark::State& state) {
  std::mt19937_64 rng(1);
  Mat<N, N> P = randomSpd<N>(rng);
  const Mat<N, N> P0 = P;
  const Mat<N, N> Phi = transition<N>(rng);
  const Mat<N, N> Qd = Mat<N, N>::Identity() * 1e-6;
  long n = 0;
  for (auto _ : state) {
    predictCovariance<N>(P, Phi, Qd);
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
    if (++n % 1000 == 0) P = P0;  // keep the values bounded
  }
}

template <int N, int M>
void BM_JosephUpdate(benchmark::State& state) {
  std::mt19937_64 rng(2);
  const Mat<N, N> P0 = randomSpd<N>(rng);
  Vec<N> x = Vec<N>::Zero();
  Mat<N, N> P = P0;
  Mat<M, N> H = Mat<M, N>::Zero();
  H.template leftCols<M>().setIdentity();  // position states observed directly
  const Mat<M, M> R = Mat<M, M>::Identity() * 4.0;
  const Vec<M> y = Vec<M>::Constant(0.5);
  for (auto _ : state) {
    P = P0;  // same input every iteration: a fair per-update cost
    const Status s = josephUpdate<N, M>(x, P, y, H, R);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}

// Cost of the P = P0 copy alone, to subtract from the update figure.
template <int N>
void BM_CopyCovariance(benchmark::State& state) {
  std::mt19937_64 rng(3);
  const Mat<N, N> P0 = randomSpd<N>(rng);
  Mat<N, N> P;
  for (auto _ : state) {
    P = P0;
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_PredictCovariance<15>);
BENCHMARK(BM_PredictCovariance<16>);
BENCHMARK(BM_JosephUpdate<15, 3>);
BENCHMARK(BM_JosephUpdate<16, 3>);
BENCHMARK(BM_CopyCovariance<16>);

BENCHMARK_MAIN();
