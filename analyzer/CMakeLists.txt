add_library(rewardc_analyzer STATIC
  evaluator.cpp
  model.cpp
  resolve.cpp
)
add_library(rewardc::analyzer ALIAS rewardc_analyzer)
target_link_libraries(rewardc_analyzer
  PUBLIC rewardc::grammar fmt::fmt Eigen3::Eigen
  PRIVATE rewardc::options)
