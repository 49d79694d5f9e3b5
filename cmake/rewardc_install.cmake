# Installation and the CMake package: `cmake --install` puts the rewardc executable in bin/,
# the runtime headers in include/rewardc/, the runtime library in lib/ and the package files
# (rewardcConfig.cmake, its version file, the exported targets and rewardc_add_agent.cmake)
# in lib/cmake/rewardc/, so that find_package(rewardc CONFIG) works in another project.
# Included by the top-level CMakeLists.txt after the targets exist; layout in docs/cmake.md.
include_guard(GLOBAL)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The executable under the name the package exports, so rewardc_add_agent() names one target
# in-tree and installed.
add_executable(rewardc::rewardc ALIAS rewardc)

set_target_properties(rewardc_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(rewardc_runtime_headers PROPERTIES EXPORT_NAME runtime_headers)

install(TARGETS rewardc rewardc_runtime rewardc_runtime_headers
  EXPORT rewardcTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/include/rewardc
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")

set(_rewardc_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rewardc)
install(EXPORT rewardcTargets
  NAMESPACE rewardc::
  DESTINATION ${_rewardc_package_dir})
configure_package_config_file(
  ${CMAKE_CURRENT_LIST_DIR}/rewardcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/rewardcConfig.cmake
  INSTALL_DESTINATION ${_rewardc_package_dir})
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/rewardcConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMajorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/rewardcConfig.cmake
  ${PROJECT_BINARY_DIR}/rewardcConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/rewardc_add_agent.cmake
  DESTINATION ${_rewardc_package_dir})
unset(_rewardc_package_dir)
