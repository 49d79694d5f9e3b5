# The decomposition report in its three formats: text, JSON and DOT.
add_library(rewardc_analyzer_report STATIC
  approximation_view.cpp
  merge_view.cpp
  module_view.cpp
  proof_summary.cpp
  report_dot.cpp
  report_json.cpp
  report_sizes.cpp
  report_text.cpp
)
add_library(rewardc::analyzer_report ALIAS rewardc_analyzer_report)
target_link_libraries(rewardc_analyzer_report
  PUBLIC rewardc::analyzer_decompose
  PRIVATE rewardc::options nlohmann_json::nlohmann_json)
