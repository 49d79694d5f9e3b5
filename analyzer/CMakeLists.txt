add_library(rewardc_analyzer STATIC
  decompose.cpp
  dynamic_modules.cpp
  evaluator.cpp
  fingerprint.cpp
  interval.cpp
  model.cpp
  module_view.cpp
  normalize.cpp
  report_dot.cpp
  report_json.cpp
  report_sizes.cpp
  report_text.cpp
  resolve.cpp
  separability.cpp
  state_count.cpp
  term_evaluator.cpp
  verification.cpp
)
add_library(rewardc::analyzer ALIAS rewardc_analyzer)
target_link_libraries(rewardc_analyzer
  PUBLIC rewardc::grammar rewardc::runtime_headers fmt::fmt Eigen3::Eigen
  PRIVATE rewardc::options nlohmann_json::nlohmann_json)
