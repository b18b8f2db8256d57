# The `nudge` command line as a whole (apps/nudge): one convention for every command, man
# pages and completion; and checks on the tree itself (no test reads outside it, the
# third-party notices are current).
if(TARGET nudge AND TARGET nudge_devices)
  nudge_add_test(nudge_cli_tests
    SOURCES test_cli_conventions.cpp
    DEPS nudge::devices nudge::control CLI11::CLI11
    LABELS cli)
  target_include_directories(nudge_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/nudge)
  set(_have_help2man 0)
  if(NUDGE_HELP2MAN)
    set(_have_help2man 1)
  endif()
  target_compile_definitions(nudge_cli_tests PRIVATE NUDGE_BINARY="$<TARGET_FILE:nudge>" NUDGE_HAVE_DEVICES=1
    NUDGE_CLI_DOCS_DIR="${NUDGE_CLI_DOCS_DIR}" NUDGE_HAVE_HELP2MAN=${_have_help2man})
  add_dependencies(nudge_cli_tests nudge nudge_cli_docs)
endif()

# No test reads a file outside the tree (checked on the test code; see the script).
add_test(NAME tree_only_paths COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tree_only_paths.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tree_only_paths PROPERTIES LABELS "tree")

# THIRD_PARTY_NOTICES matches the npm packages that are shipped (web/*/package-lock.json).
find_program(NUDGE_NODE node)
if(NUDGE_NODE)
  add_test(NAME third_party_notices_current
    COMMAND sh -c "'${NUDGE_NODE}' scripts/third_party_notices.cjs | diff -u THIRD_PARTY_NOTICES - && echo current || { echo 'regenerate: node scripts/third_party_notices.cjs > THIRD_PARTY_NOTICES'; exit 1; }"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(third_party_notices_current PROPERTIES LABELS "tree")
endif()
