# Checks of the documentation against the code. No device, no build outputs.
#   docs.oracle_rule_ids_have_headings: every oracle rule id the code cites (R<digits>.<digits>
#     anywhere under harness/, shaders/, cases/, scripts/, tests/, and the "R<digits> " rule
#     labels) has a heading in docs/oracle.md.
#   docs.oracle_check_detects_missing_heading: the same check fails a copy of docs/oracle.md
#     with a cited id's heading taken out, naming that id.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  foreach(test_and_mode IN ITEMS oracle_rule_ids_have_headings:check oracle_check_detects_missing_heading:self-check)
    string(REPLACE ":" ";" parts "${test_and_mode}")
    list(GET parts 0 test_name)
    list(GET parts 1 mode)
    add_test(NAME docs.${test_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/oracle_ids.py ${mode} ${CMAKE_SOURCE_DIR})
    set_tests_properties(docs.${test_name} PROPERTIES TIMEOUT 60 LABELS unit)
  endforeach()
endif()

# docs.cts_coverage_current: the case lists of docs/cts-coverage.md are those the cases' tags give
#   now, and every tag its table names has a case (scripts/cts-coverage --check).
# docs.cts_coverage_check_detects_problems: the same check fails a table tag with no case and a
#   stale case list (--self-check).
if(Python3_Interpreter_FOUND)
  foreach(test_and_mode IN ITEMS cts_coverage_current:--check cts_coverage_check_detects_problems:--self-check)
    string(REPLACE ":" ";" parts "${test_and_mode}")
    list(GET parts 0 test_name)
    list(GET parts 1 mode)
    add_test(NAME docs.${test_name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/cts-coverage ${mode} ${CMAKE_SOURCE_DIR})
    set_tests_properties(docs.${test_name} PROPERTIES TIMEOUT 60 LABELS unit)
  endforeach()
endif()
