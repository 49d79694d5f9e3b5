# DynamicModules: the runtime's module set, interpreting a Decomposition instead of generated
# code (for `rewardc run` and the tests that compare it with the generated agent).
add_library(rewardc_analyzer_dynamic STATIC
  dynamic_agent.cpp
  dynamic_modules.cpp
  preactivation.cpp
)
add_library(rewardc::analyzer_dynamic ALIAS rewardc_analyzer_dynamic)
target_link_libraries(rewardc_analyzer_dynamic
  PUBLIC rewardc::analyzer_decompose rewardc::runtime_headers
  PRIVATE rewardc::options)
