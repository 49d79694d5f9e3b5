# Runs `rewardc compile` for one differential agent and shows its output only when it fails,
# so that the warnings of 120 random specs (dropped constants) do not flood the build log.
# Usage: cmake -DREWARDC=<exe> -DSPEC=<spec> -DOUTPUT=<header> -DNAMESPACE=<ns> -P this file
execute_process(
  COMMAND "${REWARDC}" compile "${SPEC}" -o "${OUTPUT}" --namespace "${NAMESPACE}"
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "rewardc compile ${SPEC} failed (${result}):\n${output}")
endif()
