# ptsurg_bench: Google Benchmark programs (every bench/*.cpp) and the
# allocation check (`ptsurg_bench --alloc-check`). See docs/performance.md.
#
# bench/alloc_counter.cpp replaces global operator new and interposes malloc, so
# it must be linked into the executable itself (not a library), and the program
# has its own main() (benchmark::benchmark, not benchmark::benchmark_main).
find_package(benchmark REQUIRED)
file(GLOB PTSURG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(PTSURG_BENCH_SOURCES)
  add_executable(ptsurg_bench ${PTSURG_BENCH_SOURCES})
  target_link_libraries(ptsurg_bench PRIVATE ptsurg::core ptsurg::config benchmark::benchmark
    ptsurg_warnings)
  target_compile_definitions(ptsurg_bench PRIVATE PTSURG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
