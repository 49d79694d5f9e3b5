add_library(rewardc_grammar STATIC
  diagnostics.cpp
  lexical_check.cpp
  parse.cpp
  source_file.cpp
  spec_grammar.cpp
)
add_library(rewardc::grammar ALIAS rewardc_grammar)
target_include_directories(rewardc_grammar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rewardc_grammar
  PUBLIC Boost::headers fmt::fmt
  PRIVATE rewardc::options)
