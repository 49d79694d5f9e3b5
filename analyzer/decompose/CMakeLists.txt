# Model in, Decomposition out: normalization into terms, separability, families, relevance,
# sizes, value ranges, achievements, the arbiter's choice, merge candidates and the verification;
# and the Decomposition's residual pairs as pre-activation regions.
add_library(rewardc_analyzer_decompose STATIC
  achievements.cpp
  relabelling.cpp
  approximation.cpp
  approximation_pass.cpp
  payment_rules.cpp
  arbiter_choice.cpp
  constant_payer.cpp
  decompose.cpp
  families.cpp
  fingerprint.cpp
  interval.cpp
  merge_candidates.cpp
  module_naming.cpp
  module_sizes.cpp
  normalize.cpp
  relevance.cpp
  residual_regions.cpp
  separability.cpp
  state_count.cpp
  term_evaluator.cpp
  value_classes.cpp
  value_ranges.cpp
  verification.cpp
  warnings.cpp
)
add_library(rewardc::analyzer_decompose ALIAS rewardc_analyzer_decompose)
target_link_libraries(rewardc_analyzer_decompose
  PUBLIC rewardc::analyzer_model rewardc::runtime_headers fmt::fmt Eigen3::Eigen
  PRIVATE rewardc::options)
