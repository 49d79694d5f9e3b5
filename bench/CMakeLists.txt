# Google Benchmark programs for the performance goals of the analyzer and the agents (README.md
# here), with smoke-sized ctest entries so that CI shows they still build and run. Added after
# the tests in the top-level file, so that enable_testing() already applies here.
option(REWARDC_BUILD_BENCH "Build the benchmarks" ON)
if(NOT REWARDC_BUILD_BENCH)
  return()
endif()

find_package(benchmark REQUIRED)

function(rewardc_add_bench name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE
    rewardc::analyzer rewardc::grammar rewardc::runtime benchmark::benchmark rewardc::options)
  # The benchmarks read the example specs from the source tree, wherever they are run from.
  target_compile_definitions(${name} PRIVATE REWARDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

rewardc_add_bench(agent_bench agent_bench.cpp)
# The generated agent, side by side with the others: the header `rewardc compile` makes
# of the grid world spec (N = 10, SIZE = 20, its defaults), regenerated with the spec or rewardc.
rewardc_add_agent(bench_grid_agent SPEC ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd
  NAMESPACE bench_grid)
# Hybrid Reward Architecture's configuration on the fruit world, the generated agent beside
# the dynamic one.
rewardc_add_agent(bench_fruit_agent SPEC ${PROJECT_SOURCE_DIR}/examples/fruit.rwd
  NAMESPACE bench_fruit)
rewardc_add_agent(bench_fruit_relabel_agent SPEC ${PROJECT_SOURCE_DIR}/examples/fruit_relabel.rwd
  NAMESPACE bench_fruit_relabel)
target_link_libraries(agent_bench PRIVATE bench_grid_agent bench_fruit_agent
  bench_fruit_relabel_agent)
rewardc_add_bench(analyze_bench analyze_bench.cpp)

if(REWARDC_BUILD_TESTS)
  # Smoke runs, a few seconds each. agent_bench always runs its fixed 20 x 100,000 steps per
  # agent (its check that the four learn alike comes first, so the test fails if they do
  # not). analyze_bench runs one short measurement per case (Google Benchmark 1.7 takes
  # --benchmark_min_time as plain seconds, without the "s" suffix of later versions) and
  # only the small specs: the 100,000-goal case is for measuring, not for CI.
  add_test(NAME "bench: agent_bench smoke"
    COMMAND agent_bench)
  add_test(NAME "bench: analyze_bench smoke"
    COMMAND analyze_bench --benchmark_min_time=0.01 "--benchmark_filter=/(10|1000)$")
  set_tests_properties("bench: agent_bench smoke" "bench: analyze_bench smoke"
    PROPERTIES TIMEOUT 120 LABELS bench)
  if(REWARDC_BUILD_PYTHON)
    # The Python module's loop and batch entry point (python_bench.py), a few seconds.
    add_test(NAME "bench: python_bench smoke"
      COMMAND ${REWARDC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py
              --rewardc $<TARGET_FILE:rewardc> --steps 2000 --batch-steps 20000 --repeats 1
              --out ${CMAKE_CURRENT_BINARY_DIR})
    add_test(NAME "bench: python_bench --vector-only smoke"
      COMMAND ${REWARDC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py
              --vector-only --steps 2000 --batch-steps 20000 --repeats 1)
    set_tests_properties("bench: python_bench smoke" "bench: python_bench --vector-only smoke"
      PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 120 LABELS bench)
  endif()
endif()
