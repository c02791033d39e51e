# ptsurg_bench: Google Benchmark programs (every bench/*.cpp) and the
# allocation check (`ptsurg_bench --alloc-check`); with DDS, bench/dds (the
# ping-pong of the loop benchmark, bench/loop_bench.sh). See docs/performance.md.
#
# The counting allocator (tests/support/alloc_counter.*) replaces global operator
# new and interposes malloc, so it is linked into the executable as object code,
# and the program has its own main() (benchmark::benchmark, not benchmark_main).
find_package(benchmark REQUIRED)
include(${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cmake)
file(GLOB PTSURG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(PTSURG_BENCH_SOURCES)
  add_executable(ptsurg_bench ${PTSURG_BENCH_SOURCES} $<TARGET_OBJECTS:ptsurg_alloc_counter>)
  target_include_directories(ptsurg_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(ptsurg_bench PRIVATE ptsurg::core ptsurg::config benchmark::benchmark
    ptsurg_warnings)
  target_compile_definitions(ptsurg_bench PRIVATE PTSURG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(PTSURG_WITH_DDS)
  add_subdirectory(dds)
endif()
