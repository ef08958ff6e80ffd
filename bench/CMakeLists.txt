# Benchmarks (Google Benchmark): built in CI, never run as timed tests. Run by hand:
#   build/bin/bench_kalman --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
find_package(benchmark REQUIRED)
add_executable(bench_kalman bench_kalman.cpp)
target_link_libraries(bench_kalman PRIVATE fusion::estimation benchmark::benchmark)
fusion_warnings(bench_kalman)

# One component hop against raw Fast DDS, in one process and across two (a harness that prints
# figures): build/bin/bench_hop_latency [--samples N] [--rate-hz R]
find_package(fastrtps 2.9 REQUIRED)
add_executable(bench_hop_latency bench_hop_latency.cpp)
target_link_libraries(bench_hop_latency PRIVATE fusion::runtime fastrtps)
fusion_warnings(bench_hop_latency)

# Synchronizer throughput and added latency; replay of a 1 kHz IMU log as x real time:
#   build/bin/bench_sync_replay [--seconds S]
get_property(fusion_components GLOBAL PROPERTY FUSION_COMPONENTS)
add_executable(bench_sync_replay bench_sync_replay.cpp)
target_link_libraries(bench_sync_replay PRIVATE fusion::runtime fusion::time fusion::sensorlog
                                                ${fusion_components})
fusion_warnings(bench_sync_replay)

# INS EKF predict and updates (the update benchmarks include one predict each: subtract it).
add_executable(bench_ins bench_ins.cpp)
target_link_libraries(bench_ins PRIVATE fusion::nav benchmark::benchmark)
fusion_warnings(bench_ins)

# nav_now latency at 1 kHz, one process and three (a harness that prints figures; spawns `fusion`):
#   build/bin/bench_nav_now [--seconds S] [--rate-hz R]
add_executable(bench_nav_now bench_nav_now.cpp)
target_link_libraries(bench_nav_now PRIVATE fusion::runtime fastrtps)
target_compile_definitions(bench_nav_now PRIVATE FUSION_CLI="$<TARGET_FILE:fusion>"
                                                 FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fusion_warnings(bench_nav_now)

# Raw GNSS: single-point solution and one tightly coupled epoch of 8 satellites.
add_executable(bench_gnss bench_gnss.cpp)
target_link_libraries(bench_gnss PRIVATE fusion::gnss benchmark::benchmark)
fusion_warnings(bench_gnss)

# The AHRS core per sample on x-io's recording, beside the seed compass's maths:
#   build/bin/bench_ahrs --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
add_executable(bench_ahrs bench_ahrs.cpp)
target_link_libraries(bench_ahrs PRIVATE fusion::nav benchmark::benchmark)
target_compile_definitions(bench_ahrs PRIVATE FUSION_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
fusion_warnings(bench_ahrs)

# IMU sample -> fused state now, ROS 2 path beside the native one, one run (prints figures):
# build/bin/bench_ros2_hop LOG_FOLDER (a run folder of tests/launch/ros2_reference.yaml)
add_executable(bench_ros2_hop bench_ros2_hop.cpp)
target_link_libraries(bench_ros2_hop PRIVATE fusion::runtime fastrtps)
fusion_warnings(bench_ros2_hop)

# Receiver decoding throughput against RTKLIB's convbin (a harness that prints figures):
#   build/bin/bench_receivers [--repeat N] [FILE]
add_executable(bench_receivers bench_receivers.cpp)
target_link_libraries(bench_receivers PRIVATE fusion::gnss)
target_compile_definitions(bench_receivers PRIVATE FUSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fusion_warnings(bench_receivers)
