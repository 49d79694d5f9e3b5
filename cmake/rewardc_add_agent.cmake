# rewardc_add_agent(): compile a reward spec into an agent header at build time.
#
#   rewardc_add_agent(<target> SPEC <file.rwd>
#                     [NAMESPACE <ns>] [DEFINES <NAME=VALUE>...]
#                     [ARBITER nearest_neighbor|greatest_mass|min_worst_loss]
#                     [LEARNER q|sarsa|global_greedy|mean] [RELABEL] [REPLAY <passes>]
#                     [APPROXIMATE [FIT_WEIGHTS <W:NAME=VALUE,...>...]]
#                     [OUTPUT_NAME <name>])
#
# Runs `rewardc compile` to write ${CMAKE_CURRENT_BINARY_DIR}/rewardc_agents/<target>/<name>.hpp
# (<name> defaults to <target>) and creates the INTERFACE library <target>: linking it puts
# that directory on the include path (#include "<name>.hpp"), orders the generation before the
# consumer's compilation, and links rewardc::runtime. The header is regenerated when the spec
# or the rewardc executable changes (file-level dependencies on both), or when the arguments
# change (Ninja tracks command lines). A relative SPEC is taken from CMAKE_CURRENT_SOURCE_DIR.
#
# The compiler is the target rewardc::rewardc: inside the rewardc build an alias of the
# `rewardc` executable target (built first, then used), from an installed package the imported
# executable. Documented in docs/cmake.md.

include_guard(GLOBAL)

function(rewardc_add_agent target)
  set(_options APPROXIMATE RELABEL)
  set(_one SPEC NAMESPACE ARBITER LEARNER REPLAY OUTPUT_NAME)
  set(_multi DEFINES FIT_WEIGHTS)
  cmake_parse_arguments(PARSE_ARGV 1 _arg "${_options}" "${_one}" "${_multi}")

  set(_where "rewardc_add_agent(${target})")
  if(_arg_UNPARSED_ARGUMENTS)
    list(JOIN _arg_UNPARSED_ARGUMENTS " " _extra)
    message(FATAL_ERROR "${_where}: unexpected arguments: ${_extra}\n"
      "Usage: rewardc_add_agent(<target> SPEC <file.rwd> [NAMESPACE <ns>] "
      "[DEFINES <NAME=VALUE>...] [ARBITER <arbiter>] [LEARNER <learner>] [RELABEL] "
      "[REPLAY <passes>] [APPROXIMATE [FIT_WEIGHTS <weight>...]] [OUTPUT_NAME <name>])")
  endif()
  if(_arg_KEYWORDS_MISSING_VALUES)
    list(JOIN _arg_KEYWORDS_MISSING_VALUES ", " _missing)
    message(FATAL_ERROR "${_where}: no value given for ${_missing}")
  endif()
  if(target STREQUAL "" OR target MATCHES
     "^(SPEC|NAMESPACE|DEFINES|ARBITER|LEARNER|OUTPUT_NAME|APPROXIMATE|FIT_WEIGHTS|RELABEL|REPLAY)$")
    message(FATAL_ERROR "rewardc_add_agent: the first argument must be the name of the target "
      "to create, got '${target}'")
  endif()
  if(TARGET "${target}")
    message(FATAL_ERROR "${_where}: a target named '${target}' already exists")
  endif()
  if(NOT DEFINED _arg_SPEC)
    message(FATAL_ERROR "${_where}: SPEC <file.rwd> is required")
  endif()
  if(NOT TARGET rewardc::rewardc)
    message(FATAL_ERROR "${_where}: the rewardc compiler (target rewardc::rewardc) is not "
      "available: call find_package(rewardc CONFIG REQUIRED) first, or add the rewardc source "
      "tree with add_subdirectory")
  endif()

  # The spec, absolute; it must exist now so that a typo fails at configure time.
  cmake_path(ABSOLUTE_PATH _arg_SPEC BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    NORMALIZE OUTPUT_VARIABLE _spec)
  if(NOT EXISTS "${_spec}" OR IS_DIRECTORY "${_spec}")
    message(FATAL_ERROR "${_where}: SPEC '${_arg_SPEC}' is not a file (looked for ${_spec})")
  endif()

  set(_args "")
  foreach(_define IN LISTS _arg_DEFINES)
    if(NOT _define MATCHES "^[A-Za-z_][A-Za-z0-9_]*=.+$")
      message(FATAL_ERROR "${_where}: DEFINES entries are NAME=VALUE, got '${_define}'")
    endif()
    list(APPEND _args -D "${_define}")
  endforeach()
  if(DEFINED _arg_NAMESPACE)
    if(NOT _arg_NAMESPACE MATCHES "^[A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_][A-Za-z0-9_]*)*$")
      message(FATAL_ERROR "${_where}: NAMESPACE must be a C++ namespace name, got "
        "'${_arg_NAMESPACE}'")
    endif()
    list(APPEND _args --namespace "${_arg_NAMESPACE}")
  endif()
  if(DEFINED _arg_ARBITER)
    set(_arbiters nearest_neighbor greatest_mass min_worst_loss)
    if(NOT _arg_ARBITER IN_LIST _arbiters)
      list(JOIN _arbiters ", " _known)
      message(FATAL_ERROR "${_where}: ARBITER must be one of ${_known}; got '${_arg_ARBITER}'")
    endif()
    list(APPEND _args --arbiter "${_arg_ARBITER}")
  endif()
  if(DEFINED _arg_LEARNER)
    set(_learners q sarsa global_greedy mean)
    if(NOT _arg_LEARNER IN_LIST _learners)
      list(JOIN _learners ", " _known)
      message(FATAL_ERROR "${_where}: LEARNER must be one of ${_known}; got '${_arg_LEARNER}'")
    endif()
    list(APPEND _args --learner "${_arg_LEARNER}")
  endif()
  # Relabelled learning in the default configuration (docs/run.md); rewardc compile refuses it
  # with a learner that cannot relabel, or a spec whose modules have nothing to relabel.
  if(_arg_RELABEL)
    list(APPEND _args --relabel)
  endif()
  # Replay in the default configuration (docs/run.md, "Replay"): 0 to 100 passes, checked here
  # so that a typo fails at configure time; rewardc compile refuses it with a learner that
  # cannot replay.
  if(DEFINED _arg_REPLAY)
    if(NOT _arg_REPLAY MATCHES "^[0-9]+$" OR _arg_REPLAY GREATER 100)
      message(FATAL_ERROR "${_where}: REPLAY must be a number of passes in 0 .. 100; got "
        "'${_arg_REPLAY}'")
    endif()
    list(APPEND _args --replay "${_arg_REPLAY}")
  endif()
  # The approximate decomposition (docs/approximate.md): the header says so in its first lines.
  if(_arg_APPROXIMATE)
    list(APPEND _args --approximate)
  elseif(DEFINED _arg_FIT_WEIGHTS)
    message(FATAL_ERROR "${_where}: FIT_WEIGHTS needs APPROXIMATE")
  endif()
  foreach(_weight IN LISTS _arg_FIT_WEIGHTS)
    list(APPEND _args --fit-weight "${_weight}")
  endforeach()
  set(_name "${target}")
  if(DEFINED _arg_OUTPUT_NAME)
    if(NOT _arg_OUTPUT_NAME MATCHES "^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
      message(FATAL_ERROR "${_where}: OUTPUT_NAME must be a plain file name without directory "
        "or extension, got '${_arg_OUTPUT_NAME}'")
    endif()
    set(_name "${_arg_OUTPUT_NAME}")
  endif()

  set(_dir "${CMAKE_CURRENT_BINARY_DIR}/rewardc_agents/${target}")
  set(_header "${_dir}/${_name}.hpp")
  file(MAKE_DIRECTORY "${_dir}")
  cmake_path(RELATIVE_PATH _header BASE_DIRECTORY "${CMAKE_BINARY_DIR}"
    OUTPUT_VARIABLE _shown)

  # COMMAND names the executable target: CMake substitutes its path and orders its build first.
  # DEPENDS names it too, which adds the file-level dependency on the executable itself
  # (in-tree: the built binary; installed: the imported location), so a new compiler
  # regenerates every header.
  add_custom_command(
    OUTPUT "${_header}"
    COMMAND rewardc::rewardc compile "${_spec}" -o "${_header}" ${_args}
    DEPENDS "${_spec}" rewardc::rewardc
    COMMENT "rewardc: compiling ${_arg_SPEC} into ${_shown}"
    VERBATIM)
  add_custom_target(rewardc_generate_${target} DEPENDS "${_header}")

  add_library(${target} INTERFACE)
  # Dependencies of an INTERFACE library are followed by the targets that link it.
  add_dependencies(${target} rewardc_generate_${target})
  target_include_directories(${target} INTERFACE "$<BUILD_INTERFACE:${_dir}>")
  # rewardc::runtime, as the issue specifies: the header-only part (tables, learners,
  # arbiters, ModularAgent) and -ffp-contract=off (bit-identical to the dynamic agent),
  # plus the compiled environments an experiment runs the agent against. It is a static
  # library, so a program that uses no environment links none of them.
  target_link_libraries(${target} INTERFACE rewardc::runtime)
  set_target_properties(${target} PROPERTIES
    REWARDC_SPEC "${_spec}"
    REWARDC_HEADER "${_header}")
endfunction()
