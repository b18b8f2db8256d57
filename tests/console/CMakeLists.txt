if(NOT TARGET nudge_console)
  return()
endif()
nudge_add_test(nudge_console_tests
  SOURCES test_protocol.cpp test_access.cpp test_study.cpp
  DEPS nudge::console nlohmann_json::nlohmann_json
  LABELS console)

# End to end in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core from
# web/console/node_modules). Screenshots and the measured state rate go to
# <build>/artifacts/console/.
find_program(NUDGE_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH)
find_program(NUDGE_NODE node)
if(NUDGE_CHROMIUM AND NUDGE_NODE AND TARGET nudge
   AND EXISTS ${PROJECT_SOURCE_DIR}/web/console/node_modules/playwright-core/package.json)
  add_test(NAME console_browser_e2e
    COMMAND ${NUDGE_NODE} ${PROJECT_SOURCE_DIR}/web/console/test/e2e.mjs $<TARGET_FILE:nudge>
            ${CMAKE_BINARY_DIR}/artifacts/console
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web/console)
  set_tests_properties(console_browser_e2e PROPERTIES LABELS "browser;console" TIMEOUT 900)
else()
  message(STATUS "console: browser test disabled (needs /usr/bin/chromium, node and npm ci in web/console)")
endif()
