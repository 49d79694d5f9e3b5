# The command-line conventions rewardc and rewardc_experiments share: exact integer options and
# one-line usage errors (docs/cli.md).
add_library(rewardc_command_line STATIC command_line.cpp integer_option.cpp)
add_library(rewardc::command_line ALIAS rewardc_command_line)
target_include_directories(rewardc_command_line PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_command_line
  PUBLIC CLI11::CLI11
  PRIVATE rewardc::grammar rewardc::options fmt::fmt)
