add_executable(rewardc
  commands.cpp
  explain_command.cpp
  main.cpp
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
target_link_libraries(rewardc PRIVATE
  rewardc::analyzer rewardc::codegen rewardc::grammar rewardc::runtime rewardc::options
  rewardc::command_line CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
