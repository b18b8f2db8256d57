# Checks on the tree itself: no test reads outside it, the third-party notices are current.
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
