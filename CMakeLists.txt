cmake_minimum_required(VERSION 3.25)
project(rewardc VERSION 0.1.0 LANGUAGES CXX)

option(REWARDC_WERROR "Treat warnings as errors" OFF)
option(REWARDC_BUILD_TESTS "Build the tests" ON)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Boost 1.74 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Language level, warnings and floating-point rules shared by every target of the project.
add_library(rewardc_options INTERFACE)
add_library(rewardc::options ALIAS rewardc_options)
target_compile_features(rewardc_options INTERFACE cxx_std_20)
target_compile_options(rewardc_options INTERFACE
  -Wall -Wextra -Wpedantic
  $<$<BOOL:${REWARDC_WERROR}>:-Werror>
  # Results must be bit-identical across builds: no fused multiply-add contraction.
  -ffp-contract=off)

add_subdirectory(grammar)
add_subdirectory(analyzer)
add_subdirectory(runtime)
add_subdirectory(codegen)
add_subdirectory(driver)

# rewardc_add_agent() for in-tree users (the consumer example, tests), and `cmake --install`
# with the CMake package (docs/cmake.md).
include(cmake/rewardc_add_agent.cmake)
include(cmake/rewardc_install.cmake)

if(REWARDC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # The CMake package, in-tree (examples/consumer added here) and installed: tests/package.
  add_subdirectory(tests/package)
endif()
add_subdirectory(bench)
