# The runtime in two parts. The header-only part is all that generated agents need (tables,
# learners, arbiters, agents): its include directory, nothing else. The compiled part holds the
# environments, which experiments and `rewardc run` link; `rewardc::runtime` carries both.
add_library(rewardc_runtime_headers INTERFACE)
add_library(rewardc::runtime_headers ALIAS rewardc_runtime_headers)
target_include_directories(rewardc_runtime_headers INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(rewardc_runtime_headers INTERFACE cxx_std_20)
# Same seed, same result: a consumer compiling generated agents must not fuse a * b + c into
# an FMA, or its rewards and updates would differ in the last bit from the dynamic agent's.
target_compile_options(rewardc_runtime_headers INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-ffp-contract=off>)

add_library(rewardc_runtime STATIC
  src/environments.cpp
  src/fruit.cpp
  src/gridworld.cpp
  src/key_door.cpp
  src/taxi.cpp
  src/sid.cpp
)
add_library(rewardc::runtime ALIAS rewardc_runtime)
target_link_libraries(rewardc_runtime
  PUBLIC rewardc::runtime_headers
  # Build-only: the exported (installed) library does not carry the project's warning options.
  PRIVATE $<BUILD_INTERFACE:rewardc::options>)
