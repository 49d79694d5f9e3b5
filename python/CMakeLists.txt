# The Python module `rewardc` (docs/python.md): the extension rewardc._rewardc, built from the
# driver's code, and the pure-Python package around it, laid out in the build tree as
# ${CMAKE_BINARY_DIR}/python/rewardc so that PYTHONPATH=build/python imports it.

# Debian's interpreter by default: its packages (python3-numpy, python3-pytest) are the ones
# scripts/install_deps.sh installs. -DPython_EXECUTABLE=... picks another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

# The module is a shared object made of the project's static libraries: those are built
# position independent (the executables and tests are not affected). Without semantic
# interposition: position-independent code lets another object replace any exported function,
# so GCC inlines none of a library's own functions into their callers (SidWorld::observe
# called is_road and obstacle: 23% more instructions in SidWorld::step, 8% in a SID step of the
# dynamic agent's benchmark, than with the libraries built without the module); nothing
# replaces them. Clang assumes so already.
set(position_independent rewardc_grammar rewardc_analyzer_model rewardc_analyzer_decompose
  rewardc_analyzer_report rewardc_analyzer_dynamic rewardc_runtime rewardc_codegen
  rewardc_command_line rewardc_driver)
set_target_properties(${position_independent} PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(library IN LISTS position_independent)
  target_compile_options(${library} PRIVATE
    $<$<CXX_COMPILER_ID:GNU>:-fno-semantic-interposition>)
endforeach()

set(package_dir ${CMAKE_BINARY_DIR}/python/rewardc)
# One file per line, so that parallel branches adding files merge cleanly.
set(package_sources
  __init__.py
  _errors.py
  _training.py
  spaces.py
  __init__.pyi
  _errors.pyi
  _rewardc.pyi
  _training.pyi
  spaces.pyi
  py.typed
  )

# NO_EXTRAS: no link-time optimization or stripping, so that the module's arithmetic is the
# command's, bit for bit.
pybind11_add_module(rewardc_python MODULE NO_EXTRAS
  src/agent_batch_forms.cpp
  src/agent_binding.cpp
  src/agent_state.cpp
  src/agent_training.cpp
  src/compiler_functions.cpp
  src/environment_binding.cpp
  src/module.cpp
  src/observation.cpp
  src/python_agent.cpp
  src/signatures.cpp
  src/spec_argument.cpp
  src/vector_environment.cpp
)
set_target_properties(rewardc_python PROPERTIES
  OUTPUT_NAME _rewardc
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(rewardc_python PRIVATE rewardc::driver rewardc::options)
# The libraries' symbols stay inside the module: the module exports PyInit alone, and calls
# into the dynamic agent and the evaluator bind at link time, not through the PLT.
target_link_options(rewardc_python PRIVATE LINKER:--exclude-libs,ALL)

set(copied)
foreach(file IN LISTS package_sources)
  add_custom_command(
    OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/rewardc/${file}
            ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rewardc/${file}
    COMMENT "rewardc Python package: ${file}")
  list(APPEND copied ${package_dir}/${file})
endforeach()
add_custom_target(rewardc_python_package ALL DEPENDS ${copied})
add_dependencies(rewardc_python rewardc_python_package)

# Where `cmake --install` puts the package: the interpreter's own directory for the prefix
# (Debian's interpreter reads PREFIX/lib/python3.X/dist-packages, others site-packages).
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sys, sysconfig; v = sys.version_info; d = 'dist-packages' if sysconfig.get_default_scheme() == 'posix_local' else 'site-packages'; print(f'lib/python{v[0]}.{v[1]}/{d}')"
  OUTPUT_VARIABLE default_python_dir OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set(REWARDC_PYTHON_INSTALL_DIR ${default_python_dir} CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
install(TARGETS rewardc_python LIBRARY DESTINATION ${REWARDC_PYTHON_INSTALL_DIR}/rewardc)
install(FILES ${copied} DESTINATION ${REWARDC_PYTHON_INSTALL_DIR}/rewardc)

# The interpreter the tests, the example and the benchmark run with (tests/python, bench/).
set(REWARDC_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The Python module's interpreter")
