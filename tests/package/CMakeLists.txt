# The packaged nudge, as a user gets it. With dpkg-deb (Debian): package_deb builds the two
# .deb files of this build with cpack, unpacks them into a scratch root, runs `nudge study`
# from there and builds tests/package/consumer with find_package(nudge) against it
# (check_deb.sh). Elsewhere: package_find_package installs this build to a scratch prefix
# and builds the consumer against that (check_package.cmake). Both catch missing installed
# headers, unexported targets and dependencies the package config forgets to find.
find_program(NUDGE_DPKG_DEB dpkg-deb)
if(NUDGE_DPKG_DEB AND CMAKE_CPACK_COMMAND)
  add_test(NAME package_deb
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/deb ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER} ${CMAKE_CPACK_COMMAND})
  set_tests_properties(package_deb PROPERTIES LABELS "package" TIMEOUT 600)
else()
  add_test(NAME package_find_package
    COMMAND ${CMAKE_COMMAND}
            -DNUDGE_BUILD_DIR=${CMAKE_BINARY_DIR}
            -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package
            -DGENERATOR=${CMAKE_GENERATOR}
            -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_package.cmake)
  set_tests_properties(package_find_package PROPERTIES LABELS "package" TIMEOUT 600)
endif()
