# The paper's experiments (docs/experiments.md), built as a user would: every agent is
# generated from the example specs by rewardc_add_agent(), then linked into one executable.

# The grid world's family type does not grow with N, but N is a constant of the generated
# header, so each N is a header of its own and a translation unit of its own (about 6 s of
# compilation each). These N are generated; every other N of Figure 1 runs the dynamic agent,
# which learns bit for bit alike (docs/experiments.md, and the smoke test below checks it).
set(REWARDC_EXPERIMENTS_GRID_GOALS 1 2 3 5 10 CACHE STRING
  "Numbers of goals with a generated grid-world agent in rewardc_experiments")

# The statistics, a library of their own so that their test links them alone.
add_library(rewardc_experiments_statistics STATIC statistics.cpp)
target_include_directories(rewardc_experiments_statistics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rewardc_experiments_statistics PUBLIC rewardc::runtime_headers
  PRIVATE rewardc::options)

set(_sources main.cpp sweep.cpp figure1.cpp figure1_results.cpp figure3.cpp fruit.cpp fruit_hra.cpp
  grid_dynamic.cpp approximate.cpp)
set(_agents "")
set(REWARDC_GRID_DECLARATIONS "")
set(REWARDC_GRID_CASES_HAS "")
set(REWARDC_GRID_CASES_RUN "")
foreach(N IN LISTS REWARDC_EXPERIMENTS_GRID_GOALS)
  rewardc_add_agent(experiments_grid_agent_${N}
    SPEC ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd
    NAMESPACE grid_n${N}
    DEFINES N=${N} SIZE=20
    OUTPUT_NAME grid_agent_${N})
  list(APPEND _agents experiments_grid_agent_${N})
  configure_file(grid_generated.cpp.in grid_generated_${N}.cpp @ONLY)
  list(APPEND _sources ${CMAKE_CURRENT_BINARY_DIR}/grid_generated_${N}.cpp)
  string(APPEND REWARDC_GRID_DECLARATIONS
    "GridOutcome train_generated_grid_${N}(const GridSetup& setup, AgentConfig config);\n")
  string(APPEND REWARDC_GRID_CASES_HAS "    case ${N}:\n      return true;\n")
  string(APPEND REWARDC_GRID_CASES_RUN
    "    case ${N}:\n      return train_generated_grid_${N}(setup, config);\n")
endforeach()
configure_file(generated_grids.cpp.in generated_grids.cpp @ONLY)
list(APPEND _sources ${CMAKE_CURRENT_BINARY_DIR}/generated_grids.cpp)

# The dynamic agent reads the spec from the binary, not from the source tree.
file(READ ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd REWARDC_GRID_SPEC_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd)
configure_file(grid_spec.hpp.in grid_spec.hpp @ONLY)
# The approximate decomposition's experiment analyzes equation 6 and the coupled SID at run time.
file(READ ${PROJECT_SOURCE_DIR}/examples/gridworld_all.rwd REWARDC_GRID_ALL_SPEC_TEXT)
file(READ ${PROJECT_SOURCE_DIR}/examples/sid_coupled.rwd REWARDC_SID_COUPLED_SPEC_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/examples/gridworld_all.rwd ${PROJECT_SOURCE_DIR}/examples/sid_coupled.rwd)
configure_file(approximate_specs.hpp.in approximate_specs.hpp @ONLY)

rewardc_add_agent(experiments_sid_agent
  SPEC ${PROJECT_SOURCE_DIR}/examples/sid.rwd
  NAMESPACE sid_agent
  OUTPUT_NAME sid_agent)
rewardc_add_agent(experiments_sid_passing_agent
  SPEC ${PROJECT_SOURCE_DIR}/examples/sid_passing.rwd
  NAMESPACE sid_passing_agent
  OUTPUT_NAME sid_passing_agent)
rewardc_add_agent(experiments_fruit_agent
  SPEC ${PROJECT_SOURCE_DIR}/examples/fruit.rwd
  NAMESPACE fruit_agent
  OUTPUT_NAME fruit_agent)
# The same world as HRA's heads see it, for the relabelling agents (examples/fruit_relabel.rwd).
rewardc_add_agent(experiments_fruit_relabel_agent
  SPEC ${PROJECT_SOURCE_DIR}/examples/fruit_relabel.rwd
  NAMESPACE fruit_relabel_agent
  OUTPUT_NAME fruit_relabel_agent)

add_executable(rewardc_experiments ${_sources})
target_include_directories(rewardc_experiments PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_experiments PRIVATE
  ${_agents} experiments_sid_agent experiments_sid_passing_agent experiments_fruit_agent
  experiments_fruit_relabel_agent rewardc_experiments_statistics
  rewardc::analyzer rewardc::grammar rewardc::runtime rewardc::options
  # The command-line conventions of rewardc itself: exact integer options, one-line errors.
  rewardc::command_line CLI11::CLI11 fmt::fmt)

if(REWARDC_BUILD_TESTS)
  rewardc_add_test(experiments_statistics_tests tests/statistics_test.cpp)
  target_link_libraries(experiments_statistics_tests PRIVATE rewardc_experiments_statistics)
  rewardc_add_test(experiments_figure1_tests tests/figure1_criterion_test.cpp)
  target_include_directories(experiments_figure1_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # HRA's layout generator against golden draws of numpy and of HRA's environment.
  rewardc_add_test(experiments_fruit_hra_layouts_tests tests/fruit_hra_layouts_test.cpp)
  target_include_directories(experiments_fruit_hra_layouts_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # Reduced runs of each experiment asserting the paper's qualitative results, and the sweep
  # machinery (--jobs, --shard, restart), and its usage errors: a few seconds each
  # (tests/smoke.sh).
  foreach(_case figure1 criterion grid figure3 fruit fruit_hra jobs shard dynamic usage
      approximate)
    add_test(NAME "experiments: ${_case} smoke"
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/smoke.sh ${_case}
              $<TARGET_FILE:rewardc_experiments>
              ${CMAKE_CURRENT_BINARY_DIR}/smoke_${_case})
    set_tests_properties("experiments: ${_case} smoke" PROPERTIES TIMEOUT 120 LABELS experiments)
  endforeach()
endif()
