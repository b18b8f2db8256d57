if(NOT TARGET nudge_console)
  return()
endif()
nudge_add_test(nudge_console_tests
  SOURCES test_protocol.cpp test_access.cpp test_study.cpp
  DEPS nudge::console nlohmann_json::nlohmann_json
  LABELS console)

if(NUDGE_CONSOLE_HAS_SESSION)
  # Socket level: a websocketpp client against the real server + session on 127.0.0.1.
  find_path(NUDGE_TEST_WEBSOCKETPP_INCLUDE websocketpp/client.hpp REQUIRED)
  nudge_add_test(nudge_console_socket_tests
    SOURCES test_server_socket.cpp live_console.cpp
    DEPS nudge::console nlohmann_json::nlohmann_json
    LABELS console)
  target_include_directories(nudge_console_socket_tests SYSTEM PRIVATE ${NUDGE_TEST_WEBSOCKETPP_INCLUDE})
  target_compile_definitions(nudge_console_socket_tests PRIVATE ASIO_STANDALONE)
  # websocketpp 0.8 is not C++20-clean (see src/console/CMakeLists.txt).
  set_source_files_properties(test_server_socket.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
endif()
if(NUDGE_CONSOLE_HAS_SESSION)
  # A latched slave stall released from the page ("acknowledge"); the log tap of --record.
  nudge_add_test(nudge_console_ack_tests
    SOURCES test_session_ack.cpp test_session_log_tap.cpp
    DEPS nudge::console nudge::sim nlohmann_json::nlohmann_json
    LABELS console)
endif()
if(NUDGE_CONSOLE_HAS_SESSION AND TARGET nudge_physics)
  # `nudge console --slave mujoco`: the session on the physics slave with the table cue.
  nudge_add_test(nudge_console_mujoco_tests
    SOURCES test_session_mujoco.cpp
    DEPS nudge::console nudge::physics nlohmann_json::nlohmann_json
    LABELS console)
endif()
if(TARGET nudge)
  # CLI smoke: the MuJoCo console starts, serves and stops cleanly (or says why it cannot).
  add_test(NAME console_cli_mujoco_smoke
    COMMAND $<TARGET_FILE:nudge> console --slave mujoco --port 0 --duration 1.5)
  if(TARGET nudge_physics)
    set_tests_properties(console_cli_mujoco_smoke PROPERTIES LABELS console TIMEOUT 60
      PASS_REGULAR_EXPRESSION "slave mujoco, arm viper850\\).*stopped\\. .*loop ticks [1-9]")
  else()
    set_tests_properties(console_cli_mujoco_smoke PROPERTIES LABELS console TIMEOUT 60
      PASS_REGULAR_EXPRESSION "not available in this build")
  endif()
endif()

# End to end in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core from
# web/console/node_modules). Screenshots and the measured state rate go to
# <build>/artifacts/console/.
find_program(NUDGE_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH)
find_program(NUDGE_NODE node)
# playwright-core (web/console's lock file) refuses to start under node < 20, which is what
# Debian 12's own nodejs package is (18.x): the test is then left out, with a message.
set(NUDGE_NODE_OK OFF)
if(NUDGE_NODE)
  execute_process(COMMAND ${NUDGE_NODE} --version OUTPUT_VARIABLE _nudge_node_version
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _nudge_node_rc)
  string(REGEX MATCH "^v([0-9]+)" _nudge_node_major "${_nudge_node_version}")
  if(_nudge_node_rc EQUAL 0 AND CMAKE_MATCH_1 GREATER_EQUAL 20)
    set(NUDGE_NODE_OK ON)
  elseif(_nudge_node_rc EQUAL 0)
    message(STATUS "console: browser test disabled: node ${_nudge_node_version} < 20 (playwright-core needs 20)")
  endif()
endif()
if(NUDGE_CHROMIUM AND NUDGE_NODE_OK AND TARGET nudge
   AND EXISTS ${PROJECT_SOURCE_DIR}/web/console/node_modules/playwright-core/package.json)
  add_test(NAME console_browser_e2e
    COMMAND ${NUDGE_NODE} ${PROJECT_SOURCE_DIR}/web/console/test/e2e.mjs $<TARGET_FILE:nudge>
            ${CMAKE_BINARY_DIR}/artifacts/console
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web/console)
  set_tests_properties(console_browser_e2e PROPERTIES LABELS "browser;console" TIMEOUT 900)
else()
  message(STATUS "console: browser test disabled (needs /usr/bin/chromium, node and npm ci in web/console)")
endif()
