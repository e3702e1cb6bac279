# lazo benchmarks (Google Benchmark). Built when LAZO_BUILD_BENCH is ON (release preset; the
# debug preset turns it off). Performance claims live here, as ratios against peers measured in
# the same run (bench/run_peers.py), never as timed assertions in tests.
find_package(benchmark REQUIRED)

add_executable(lazo_bench_sgp4 bench_sgp4.cpp)
target_link_libraries(lazo_bench_sgp4 PRIVATE lazo::core benchmark::benchmark
  $<BUILD_INTERFACE:lazo_warnings>)
set_target_properties(lazo_bench_sgp4 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The 1 ms az/el track of a LEO pass and the pass search per satellite-day
# (bench/run_track_peers.sh times satellite.js and Skyfield on the same cases in the same run).
add_executable(lazo_bench_track bench_track.cpp)
target_link_libraries(lazo_bench_track PRIVATE lazo::core benchmark::benchmark
  $<BUILD_INTERFACE:lazo_warnings>)
set_target_properties(lazo_bench_track PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
