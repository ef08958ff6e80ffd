# Benchmarks (Google Benchmark): built in CI, never run as timed tests. Run by hand:
#   build/bin/bench_kalman --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
find_package(benchmark REQUIRED)
add_executable(bench_kalman bench_kalman.cpp)
target_link_libraries(bench_kalman PRIVATE fusion::estimation benchmark::benchmark)
fusion_warnings(bench_kalman)
