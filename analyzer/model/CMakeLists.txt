# The Model: the spec's names resolved and typed, sensors as flat observation slots, the
# expression IR; and the reference evaluator that defines what a reward means.
add_library(rewardc_analyzer_model STATIC
  constant_evaluation.cpp
  declarations.cpp
  division_check.cpp
  evaluator.cpp
  evaluator_program.cpp
  expressions.cpp
  index_check.cpp
  model.cpp
  operators.cpp
  read_set.cpp
  resolve.cpp
)
add_library(rewardc::analyzer_model ALIAS rewardc_analyzer_model)
target_link_libraries(rewardc_analyzer_model
  PUBLIC rewardc::grammar fmt::fmt
  PRIVATE rewardc::options)
