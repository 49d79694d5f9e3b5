find_package(Catch2 2.13 REQUIRED)
include(Catch)

# One Catch2 main for every test executable, compiled once.
add_library(rewardc_catch_main STATIC catch_main.cpp)
target_link_libraries(rewardc_catch_main PUBLIC Catch2::Catch2 PRIVATE rewardc::options)
# Catch2's runner is 20 s of CPU at -O2 and runs no code under test: unoptimized and without
# the sanitizers it builds in a few seconds, and the tests it links lose nothing.
target_compile_options(rewardc_catch_main PRIVATE -O0 -fno-sanitize=all)

# Helpers shared by the tests: running the rewardc binary, reading test data, random specs.
add_library(rewardc_test_support STATIC support/files.cpp support/run_command.cpp
  support/spec_generator.cpp)
target_include_directories(rewardc_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_test_support PUBLIC rewardc::options PRIVATE rewardc::runtime_headers)
target_compile_definitions(rewardc_test_support PUBLIC
  REWARDC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  REWARDC_BINARY="$<TARGET_FILE:rewardc>"
  REWARDC_TEST_SAMPLE=$<BOOL:${REWARDC_TEST_SAMPLE}>)

# Checks that only compile (the generated headers at -O3; under g++ and clang++ in cli_tests'
# compile tests) ask the same of the compiler whatever this build's flags, so the sanitizer pass
# of scripts/test.sh turns them off (docs/testing.md).
option(REWARDC_COMPILE_CHECKS "Build the compile-only checks of the generated headers" ON)

# A hang guard, not a speed target: no test comes near it (sanitized builds raise it).
set(REWARDC_TEST_TIMEOUT 120 CACHE STRING "Seconds before ctest calls a test hung")

# Flags for the test programs alone, after the build's: the sanitizer pass compiles them at
# -O0 (scripts/configure.sh), which halves its build, while the code under test (the libraries,
# the rewardc command the tests run) keeps the build's -O1.
set(REWARDC_TEST_COMPILE_OPTIONS "" CACHE STRING "Compile options of the test programs only")

# NEEDS_COMMAND: the tests run the rewardc command, which is then built first. Only those
# wait for it: with Ninja a target's dependencies hold back the compiling of its sources too,
# and the largest test unit started late behind the command and ran alone at the build's end.
function(rewardc_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NEEDS_COMMAND" "" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_compile_options(${name} PRIVATE ${REWARDC_TEST_COMPILE_OPTIONS})
  target_link_libraries(${name} PRIVATE
    rewardc_catch_main rewardc_test_support rewardc::analyzer rewardc::grammar rewardc::runtime
    rewardc::options)
  if(arg_NEEDS_COMMAND)
    add_dependencies(${name} rewardc)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES TIMEOUT ${REWARDC_TEST_TIMEOUT})
endfunction()

# The parts' unit tests: none compares code compiled two ways, so running them under the
# sanitizers alone loses nothing (REWARDC_UNIT_TESTS, docs/testing.md).
if(REWARDC_UNIT_TESTS)
  rewardc_add_test(grammar_tests grammar/parse_test.cpp grammar/diagnostics_test.cpp)
  rewardc_add_test(analyzer_tests analyzer/resolve_test.cpp analyzer/evaluator_test.cpp
    analyzer/evaluator_program_test.cpp analyzer/examples_test.cpp analyzer/decompose_test.cpp
    analyzer/dynamic_modules_test.cpp
    analyzer/analysis_diagnostics_test.cpp analyzer/spec_generator_test.cpp
    analyzer/dynamic_agent_test.cpp analyzer/objective_test.cpp analyzer/soundness_test.cpp
    analyzer/report_terms_test.cpp analyzer/report_signs_test.cpp analyzer/merge_candidates_test.cpp
    analyzer/approximation_test.cpp analyzer/report_approximation_test.cpp
    analyzer/preactivation_plan_test.cpp analyzer/value_memo_test.cpp)
  rewardc_add_test(bad_input_tests bad_input/bad_input_test.cpp NEEDS_COMMAND)
  rewardc_add_test(runtime_tests runtime/observation_layout_test.cpp)
  rewardc_add_test(environment_tests runtime/gridworld_test.cpp runtime/fruit_test.cpp
    runtime/sid_test.cpp runtime/taxi_test.cpp)
endif()
rewardc_add_test(cli_tests cli/cli_test.cpp cli/analyze_test.cpp cli/run_test.cpp
  cli/compile_test.cpp cli/usage_test.cpp cli/integer_option_test.cpp cli/explain_test.cpp
  cli/approximate_report_test.cpp cli/settings_test.cpp cli/output_safety_test.cpp NEEDS_COMMAND)
target_link_libraries(cli_tests PRIVATE rewardc::command_line rewardc::driver)
target_compile_definitions(cli_tests PRIVATE
  REWARDC_COMPILE_CHECKS=$<BOOL:${REWARDC_COMPILE_CHECKS}>)
rewardc_add_test(runtime_core_tests runtime/rng_test.cpp runtime/arbiter_test.cpp
  runtime/learner_test.cpp runtime/modular_agent_test.cpp runtime/monolithic_agent_test.cpp
  runtime/checkpoint_test.cpp runtime/arbitration_loss_test.cpp runtime/arbitration_stats_test.cpp
  runtime/merging_test.cpp runtime/preactivation_test.cpp runtime/relabel_test.cpp
  runtime/replay_test.cpp)
# One unit: its files share the test module sets' agents, which a second batch would compile
# again.
set_target_properties(runtime_core_tests PROPERTIES UNITY_BUILD_BATCH_SIZE 16)

if(REWARDC_GENERATED_AGENT_TESTS OR REWARDC_COMPILE_CHECKS)
  # Generated agents: the examples and two specs that exercise mangling and every kind of
  # generated piece, several headers in one translation unit.
  rewardc_add_agent(codegen_gridworld SPEC ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd
    NAMESPACE gen_grid)
  rewardc_add_agent(codegen_sid SPEC ${PROJECT_SOURCE_DIR}/examples/sid.rwd NAMESPACE gen_sid)
  rewardc_add_agent(codegen_fruit SPEC ${PROJECT_SOURCE_DIR}/examples/fruit.rwd
    NAMESPACE gen_fruit LEARNER sarsa)
  rewardc_add_agent(codegen_fruit_relabel SPEC ${PROJECT_SOURCE_DIR}/examples/fruit_relabel.rwd
    NAMESPACE gen_fruit_relabel LEARNER mean RELABEL REPLAY 2)
  rewardc_add_agent(codegen_names SPEC codegen/specs/names.rwd)
  rewardc_add_agent(codegen_constructs SPEC codegen/specs/constructs.rwd)
  rewardc_add_agent(codegen_ranges SPEC codegen/specs/ranges.rwd)
  rewardc_add_agent(codegen_language SPEC codegen/specs/language.rwd)
  rewardc_add_agent(codegen_families SPEC codegen/specs/families.rwd)
  rewardc_add_agent(codegen_grid SPEC codegen/specs/grid.rwd)
  rewardc_add_agent(codegen_transition SPEC codegen/specs/transition.rwd)
  rewardc_add_agent(codegen_gridworld_all SPEC ${PROJECT_SOURCE_DIR}/examples/gridworld_all.rwd
    NAMESPACE gen_grid_all APPROXIMATE)
  rewardc_add_agent(codegen_sid_coupled SPEC ${PROJECT_SOURCE_DIR}/examples/sid_coupled.rwd
    NAMESPACE gen_sid_coupled APPROXIMATE)
  rewardc_add_agent(codegen_taxi SPEC ${PROJECT_SOURCE_DIR}/examples/taxi.rwd NAMESPACE gen_taxi)
endif()
if(REWARDC_GENERATED_AGENT_TESTS)
  rewardc_add_test(codegen_tests codegen/codegen_test.cpp)
  target_link_libraries(codegen_tests PRIVATE codegen_gridworld codegen_sid codegen_fruit
    codegen_fruit_relabel codegen_names codegen_constructs codegen_ranges codegen_language
    codegen_families codegen_grid
    codegen_transition codegen_gridworld_all codegen_sid_coupled codegen_taxi rewardc::codegen)
endif()
if(REWARDC_COMPILE_CHECKS)
  # The same headers at -O3, where the warnings of the optimizer's flow analysis appear: built
  # with the tests, so that with REWARDC_WERROR a warning fails the build; run, it does nothing.
  # Not rewardc::options: a user's flags, without the project's allowance for GCC 12's -Wrestrict.
  add_executable(codegen_optimized_headers codegen/optimized_headers.cpp)
  target_compile_options(codegen_optimized_headers PRIVATE -O3 -Wall -Wextra -Wpedantic
    $<$<BOOL:${REWARDC_WERROR}>:-Werror>)
  target_link_libraries(codegen_optimized_headers PRIVATE codegen_gridworld codegen_sid
    codegen_fruit codegen_names codegen_constructs codegen_ranges codegen_language codegen_families
    codegen_grid codegen_transition codegen_gridworld_all codegen_sid_coupled codegen_taxi)
  add_test(NAME "codegen: the generated headers build warning-free at -O3"
    COMMAND codegen_optimized_headers)
endif()

if(REWARDC_GENERATED_AGENT_TESTS)
  # docs/codegen.md's example program, compiled against the header it names and run: its
  # greedy episode after training must visit every goal (codegen_test.cpp checks that the
  # document quotes the file).
  rewardc_add_agent(docs_gridworld_agent SPEC ${PROJECT_SOURCE_DIR}/examples/gridworld_latched.rwd
    OUTPUT_NAME gridworld_agent)
  add_executable(docs_train_gridworld ${PROJECT_SOURCE_DIR}/docs/examples/train_gridworld.cpp)
  target_link_libraries(docs_train_gridworld PRIVATE docs_gridworld_agent rewardc::options)
  add_test(NAME "docs: codegen.md's example trains an agent that visits every goal"
    COMMAND docs_train_gridworld)
  set_tests_properties("docs: codegen.md's example trains an agent that visits every goal"
    PROPERTIES TIMEOUT ${REWARDC_TEST_TIMEOUT} PASS_REGULAR_EXPRESSION "every goal visited")
endif()

# Random specs and the examples through `rewardc compile`, bit for bit against the evaluator.
add_subdirectory(differential)

# The Python module (python/, docs/python.md).
if(REWARDC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
