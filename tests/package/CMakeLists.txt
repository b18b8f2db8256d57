# find_package(nudge) from outside: install this build to a scratch prefix, configure and
# build tests/package/consumer against it, run it. Catches missing installed headers,
# unexported targets and dependencies the package config forgets to find.
add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
          -DNUDGE_BUILD_DIR=${CMAKE_BINARY_DIR}
          -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package
          -DGENERATOR=${CMAKE_GENERATOR}
          -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
set_tests_properties(package_find_package PROPERTIES LABELS "package" TIMEOUT 600)
