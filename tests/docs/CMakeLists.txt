# The documents' console sessions run against the built commands, so that README.md and docs/
# cannot drift from what the tool prints (check_documented_commands.py; docs/testing.md,
# "Documented sessions"), and the check that no document or source names a tracker issue by
# number. Added from the top level after examples/experiments, whose program the sessions use.
# The standard library is all the checker needs, so Debian's interpreter does.
set(REWARDC_DOCS_PYTHON /usr/bin/python3 CACHE FILEPATH "The interpreter of the documents' checks")

set(docs_checker ${CMAKE_CURRENT_SOURCE_DIR}/check_documented_commands.py)
set(docs_experiments)
if(TARGET rewardc_experiments)
  set(docs_experiments --experiments $<TARGET_FILE:rewardc_experiments>)
endif()
add_test(NAME "docs: the documented sessions print what the documents say"
  COMMAND ${REWARDC_DOCS_PYTHON} ${docs_checker} --source-dir ${PROJECT_SOURCE_DIR}
          --rewardc $<TARGET_FILE:rewardc> ${docs_experiments})
set_tests_properties("docs: the documented sessions print what the documents say" PROPERTIES
  TIMEOUT ${REWARDC_TEST_TIMEOUT} LABELS docs)

add_test(NAME "docs: no tracker issue numbers in the documents and sources"
  COMMAND ${REWARDC_DOCS_PYTHON} ${docs_checker} --source-dir ${PROJECT_SOURCE_DIR}
          --issue-references README.md docs bench examples tests runtime analyzer codegen
          driver python command_line grammar fuzz scripts cmake)
set_tests_properties("docs: no tracker issue numbers in the documents and sources" PROPERTIES
  TIMEOUT ${REWARDC_TEST_TIMEOUT} LABELS docs)
