# The subcommands as a library, so that the `rewardc` command and the Python module
# (python/) run the same code; the command is main.cpp's argument parsing on top.
add_library(rewardc_driver STATIC
  agent_settings.cpp
  commands.cpp
  explain_command.cpp
  observation_input.cpp
  output_file.cpp
  run_agent.cpp
  run_command.cpp
  run_environment.cpp
  run_options.cpp
  run_preactivation.cpp
  run_summary.cpp
  run_training.cpp
  spec_input.cpp
)
add_library(rewardc::driver ALIAS rewardc_driver)
target_include_directories(rewardc_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_driver
  PUBLIC rewardc::analyzer rewardc::codegen rewardc::grammar rewardc::runtime
         rewardc::command_line nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE rewardc::options)

add_executable(rewardc main.cpp)
target_link_libraries(rewardc PRIVATE rewardc::driver rewardc::options CLI11::CLI11)
