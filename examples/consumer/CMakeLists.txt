# A project that uses rewardc as a user would: compile a spec into an agent header at build
# time and train the agent on the runtime's grid world. It builds against an installed rewardc
# (find_package) or inside the rewardc tree (add_subdirectory, where the targets exist already).
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)

if(NOT TARGET rewardc::runtime)
  find_package(rewardc 0.1 CONFIG REQUIRED)
endif()

# grid_agent: an INTERFACE library with the generated grid_agent.hpp on its include path.
rewardc_add_agent(grid_agent
  SPEC grid.rwd
  NAMESPACE grid
  DEFINES N=3 SIZE=5
  ARBITER nearest_neighbor
  LEARNER q)

add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic)
endif()
# grid_agent brings rewardc::runtime, which has rewardc::GridWorld.
target_link_libraries(consumer PRIVATE grid_agent)
