# The Python module's tests (pytest, Debian's python3-pytest), one ctest entry per file so
# that they run in parallel, and a smoke run of the example in examples/python.
set(python_test_environment
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "REWARDC_BINARY=$<TARGET_FILE:rewardc>"
  "REWARDC_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "REWARDC_BUILD_DIR=${CMAKE_BINARY_DIR}")
# One file per line, so that parallel branches adding files merge cleanly.
foreach(file
    test_compiler
    test_agent
    test_training
    test_gym_conventions
    test_callbacks
    test_vector_training
    test_docs_examples
    test_batch
    test_threads
    test_pickle_agent
    test_environment
    test_vector_environment
    test_package
    test_signatures
    test_typing
    )
  add_test(NAME "python: ${file}"
    COMMAND ${REWARDC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/${file}.py)
  set_tests_properties("python: ${file}" PROPERTIES
    ENVIRONMENT "${python_test_environment}" TIMEOUT ${REWARDC_TEST_TIMEOUT} LABELS python)
endforeach()
add_test(NAME "python: example fruit_collection smoke"
  COMMAND ${REWARDC_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/fruit_collection.py
          --steps 2000)
set_tests_properties("python: example fruit_collection smoke" PROPERTIES
  ENVIRONMENT "${python_test_environment}" TIMEOUT ${REWARDC_TEST_TIMEOUT} LABELS python)

# The from-scratch `pip install .` (test_package.py's from_scratch test: it compiles the module
# and the libraries it links again, several minutes on two cores) and the refusal of a plain
# virtual environment (5 s), not in the default run. -DREWARDC_SLOW_TESTS=ON, `ctest -L slow`.
option(REWARDC_SLOW_TESTS "Register the slow tests (label slow), such as a from-scratch pip install" OFF)
if(REWARDC_SLOW_TESTS)
  add_test(NAME "python: test_package slow"
    COMMAND ${REWARDC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_package.py -k "from_scratch or plain")
  set_tests_properties("python: test_package slow" PROPERTIES
    ENVIRONMENT "${python_test_environment};REWARDC_SLOW_TESTS=1" TIMEOUT 3600
    LABELS "python;slow")
endif()
