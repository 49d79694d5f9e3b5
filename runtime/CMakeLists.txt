# The header-only part that generated agents use; later also the compiled part (environments,
# experiments, checkpoints).
add_library(rewardc_runtime INTERFACE)
add_library(rewardc::runtime ALIAS rewardc_runtime)
target_include_directories(rewardc_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(rewardc_runtime INTERFACE cxx_std_20)
target_link_libraries(rewardc_runtime INTERFACE Eigen3::Eigen)
