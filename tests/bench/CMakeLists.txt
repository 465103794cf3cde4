# Google Benchmark suite: built only with -DSIDESLIP_BUILD_BENCHMARKS=ON (the
# `bench` preset) and run by scripts/run-benchmarks; never a ctest test, so no
# timing is ever asserted.
if(NOT SIDESLIP_BUILD_BENCHMARKS)
  return()
endif()
if(NOT TARGET sideslip_host)
  message(FATAL_ERROR "the benchmarks need the host library (SIDESLIP_BUILD_TOOLS=ON)")
endif()
find_package(benchmark REQUIRED)
find_package(GTest REQUIRED)  # test_support.hpp (synthetic_drive) includes gtest.h
find_package(Threads REQUIRED)  # the stack-painting measurement runs the step on its own thread

# The step functions whose stack depth is reported live in their own TU so that
# GCC's -fstack-usage / -fcallgraph-info=su output (.su, .ci beside the object)
# covers exactly the step call chain and nothing of the benchmark harness.
add_library(sideslip_bench_stack OBJECT step_stack.cpp)
target_link_libraries(sideslip_bench_stack PRIVATE sideslip_core_strict)
target_compile_options(sideslip_bench_stack PRIVATE -fstack-usage -fcallgraph-info=su)
sideslip_project_options(sideslip_bench_stack)

add_executable(sideslip_bench bench_main.cpp $<TARGET_OBJECTS:sideslip_bench_stack>)
target_link_libraries(sideslip_bench PRIVATE sideslip_core sideslip_host benchmark::benchmark
                      GTest::gtest Threads::Threads)
target_compile_definitions(sideslip_bench PRIVATE
  SIDESLIP_STANFORD_DIR="${SIDESLIP_STANFORD_DIR}"
  SIDESLIP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SIDESLIP_BENCH_FLAGS="${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE} -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wsign-conversion -Werror -ffp-contract=off -std=c++17")
target_include_directories(sideslip_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/core
                           ${CMAKE_SOURCE_DIR}/tests/canlog)
sideslip_project_options(sideslip_bench)
