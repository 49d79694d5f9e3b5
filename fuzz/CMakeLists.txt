# The fuzz targets (docs/testing.md). With REWARDC_FUZZ=ON and clang, each is a libFuzzer
# program (scripts/fuzz.sh builds them in build-fuzz/ and runs a campaign); with the tests,
# each is also a replay program that ctest runs over the whole corpus, under any compiler.
set(_fuzz_targets parse analyze compile mutate)
if(NOT REWARDC_FUZZ AND NOT REWARDC_BUILD_TESTS)
  return()
endif()

# The mutator of the structure-aware target, and the tests' random spec generator it draws
# fresh specs from.
add_library(rewardc_fuzz_mutator STATIC
  spec_mutator.cpp ${PROJECT_SOURCE_DIR}/tests/support/spec_generator.cpp)
target_include_directories(rewardc_fuzz_mutator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_fuzz_mutator PRIVATE rewardc::options rewardc::runtime_headers)

function(rewardc_fuzz_sources target name)
  target_sources(${target} PRIVATE fuzz_${name}.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE
    rewardc::codegen rewardc::analyzer rewardc::grammar rewardc::options)
  if(name STREQUAL "mutate")
    target_link_libraries(${target} PRIVATE rewardc_fuzz_mutator)
  endif()
endfunction()

if(REWARDC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "REWARDC_FUZZ needs clang (libFuzzer); configure with "
      "-DCMAKE_CXX_COMPILER=clang++, as scripts/fuzz.sh does")
  endif()
  foreach(name IN LISTS _fuzz_targets)
    add_executable(fuzz_${name})
    rewardc_fuzz_sources(fuzz_${name} ${name})
    # The rest of the build is instrumented with -fsanitize=fuzzer-no-link (scripts/fuzz.sh);
    # this links libFuzzer's main.
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(REWARDC_BUILD_TESTS AND REWARDC_UNIT_TESTS)
  foreach(name IN LISTS _fuzz_targets)
    add_executable(fuzz_replay_${name} replay_main.cpp)
    rewardc_fuzz_sources(fuzz_replay_${name} ${name})
    target_compile_definitions(fuzz_replay_${name} PRIVATE
      REWARDC_TEST_SAMPLE=$<BOOL:${REWARDC_TEST_SAMPLE}>)
    # Every corpus file through every target: a crash found by one target is replayed by all.
    add_test(NAME "fuzz: replay ${name}"
      COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    set_tests_properties("fuzz: replay ${name}" PROPERTIES TIMEOUT 300 LABELS fuzz)
  endforeach()
endif()
