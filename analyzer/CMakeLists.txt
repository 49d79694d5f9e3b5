# The analyzer, one library per phase, each using only the ones before it:
# model (names, types, the expression IR, the reference evaluator) -> decompose (the
# Decomposition and the proofs behind it) -> report (text, JSON, DOT), and dynamic (the
# module set that interprets a Decomposition for `rewardc run` and the tests).
# rewardc::analyzer is all four, for the driver and the tests.
add_subdirectory(model)
add_subdirectory(decompose)
add_subdirectory(report)
add_subdirectory(dynamic)

add_library(rewardc_analyzer INTERFACE)
add_library(rewardc::analyzer ALIAS rewardc_analyzer)
target_link_libraries(rewardc_analyzer INTERFACE
  rewardc::analyzer_model rewardc::analyzer_decompose rewardc::analyzer_report
  rewardc::analyzer_dynamic)
