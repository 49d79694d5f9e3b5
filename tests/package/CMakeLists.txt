# The build integration, both ways (docs/cmake.md):
# - in-tree: examples/consumer is added here with add_subdirectory, so the main build
#   generates its header with the `rewardc` it builds and compiles it with the project's
#   warnings; its program runs as a test;
# - installed: package_test.sh installs this build into a prefix under the build tree and
#   builds a copy of examples/consumer against it with find_package(rewardc), then checks
#   regeneration, spec errors and argument errors. The steps are chained with fixtures.

# The consumer is a project of its own; inside this tree it finds the targets defined already.
set(CMAKE_COMPILE_WARNING_AS_ERROR ${REWARDC_WERROR})
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer)

add_test(NAME "package: in-tree consumer" COMMAND consumer)
set_tests_properties("package: in-tree consumer" PROPERTIES
  PASS_REGULAR_EXPRESSION "greedy episode: 3 of 3 goals"
  FAIL_REGULAR_EXPRESSION "error"
  LABELS package)

set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
function(rewardc_package_test step)
  add_test(NAME "package: ${step}"
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${step}
      ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${_work}
      ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER} "${CMAKE_BUILD_TYPE}" ${CMAKE_INSTALL_LIBDIR})
  set_tests_properties("package: ${step}" PROPERTIES TIMEOUT 120 LABELS package)
endfunction()

rewardc_package_test(dependencies)
rewardc_package_test(install)
rewardc_package_test(consumer)
rewardc_package_test(regenerate)
rewardc_package_test(spec-error)
rewardc_package_test(arguments)
set_tests_properties("package: install" PROPERTIES FIXTURES_SETUP rewardc_prefix)
if(REWARDC_BUILD_PYTHON)
  rewardc_package_test(python)
  set_tests_properties("package: python" PROPERTIES FIXTURES_REQUIRED rewardc_prefix
    ENVIRONMENT "REWARDC_PYTHON=${REWARDC_PYTHON_EXECUTABLE};REWARDC_PYTHON_DIR=${REWARDC_PYTHON_INSTALL_DIR}")
endif()
set_tests_properties("package: consumer" PROPERTIES
  FIXTURES_REQUIRED rewardc_prefix FIXTURES_SETUP rewardc_consumer)
set_tests_properties("package: regenerate" PROPERTIES
  FIXTURES_REQUIRED "rewardc_prefix;rewardc_consumer")
set_tests_properties("package: spec-error" "package: arguments" PROPERTIES
  FIXTURES_REQUIRED rewardc_prefix)
