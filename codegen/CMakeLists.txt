add_library(rewardc_codegen STATIC
  expression_emitter.cpp
  header.cpp
  names.cpp
)
add_library(rewardc::codegen ALIAS rewardc_codegen)
target_link_libraries(rewardc_codegen
  PUBLIC rewardc::analyzer fmt::fmt
  PRIVATE rewardc::options)
