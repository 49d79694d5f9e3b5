# The header generator: header.cpp writes the sections in order, one file per part of the
# generated header (header_writer.hpp lists them).
add_library(rewardc_codegen STATIC
  agent_glue.cpp
  detail_namespace.cpp
  dispatchers.cpp
  expression_emitter.cpp
  family_members.cpp
  header.cpp
  header_preamble.cpp
  module_struct.cpp
  names.cpp
  observation_class.cpp
  residual_data.cpp
  reward_range.cpp
  task_constants.cpp
)
add_library(rewardc::codegen ALIAS rewardc_codegen)
target_link_libraries(rewardc_codegen
  PUBLIC rewardc::analyzer fmt::fmt
  PRIVATE rewardc::options)
