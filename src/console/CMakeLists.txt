# Browser operator console: HTTP + WebSocket server, protocol, study protocol, session.
find_path(NUDGE_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(NUDGE_ASIO_INCLUDE asio.hpp REQUIRED)
find_package(Threads REQUIRED)

# The session (loop + slave + device) needs sim, runtime and devices; the transport and the
# study protocol need only control.
set(_console_sources protocol.cpp access.cpp server.cpp study.cpp trial_meter.cpp)
set(_console_deps nudge::control nudge::study)
if(TARGET nudge_sim AND TARGET nudge_runtime AND TARGET nudge_devices)
  list(APPEND _console_sources session.cpp state_view.cpp trial_recorder.cpp)
  list(APPEND _console_deps nudge::sim nudge::runtime nudge::devices)
  set(NUDGE_CONSOLE_HAS_SESSION ON CACHE INTERNAL "")
else()
  set(NUDGE_CONSOLE_HAS_SESSION OFF CACHE INTERNAL "")
  message(STATUS "console: sim/runtime/devices not built yet: no session (nudge console disabled)")
endif()
nudge_add_module(console
  SOURCES ${_console_sources}
  PUBLIC_DEPS ${_console_deps}
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)
target_include_directories(nudge_console SYSTEM PRIVATE ${NUDGE_WEBSOCKETPP_INCLUDE} ${NUDGE_ASIO_INCLUDE})
target_compile_definitions(nudge_console PRIVATE ASIO_STANDALONE)
# websocketpp 0.8's headers use template-ids on constructors, which C++20 forbids: this one
# translation unit (it includes only C++17-clean nudge headers) is compiled as C++17.
set_source_files_properties(server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# The front end served by `nudge console`: web/console/public plus three.js from npm,
# copied into the build tree (nothing is fetched at run time).
set(NUDGE_CONSOLE_WEB_SRC ${PROJECT_SOURCE_DIR}/web/console)
set(NUDGE_CONSOLE_WEB_DIR ${CMAKE_BINARY_DIR}/share/nudge/console CACHE INTERNAL "served console files")
file(GLOB NUDGE_CONSOLE_PUBLIC CONFIGURE_DEPENDS ${NUDGE_CONSOLE_WEB_SRC}/public/*)
set(_three ${NUDGE_CONSOLE_WEB_SRC}/node_modules/three)
if(EXISTS ${_three}/build/three.module.js)
  set(_vendor ${_three}/build/three.module.js ${_three}/build/three.core.js
              ${_three}/examples/jsm/controls/OrbitControls.js)
  add_custom_command(OUTPUT ${NUDGE_CONSOLE_WEB_DIR}/index.html
    COMMAND ${CMAKE_COMMAND} -E make_directory ${NUDGE_CONSOLE_WEB_DIR}/vendor/addons/controls
    COMMAND ${CMAKE_COMMAND} -E copy ${NUDGE_CONSOLE_PUBLIC} ${NUDGE_CONSOLE_WEB_DIR}/
    COMMAND ${CMAKE_COMMAND} -E copy ${_three}/build/three.module.js ${_three}/build/three.core.js
            ${NUDGE_CONSOLE_WEB_DIR}/vendor/
    COMMAND ${CMAKE_COMMAND} -E copy ${_three}/examples/jsm/controls/OrbitControls.js
            ${NUDGE_CONSOLE_WEB_DIR}/vendor/addons/controls/
    DEPENDS ${NUDGE_CONSOLE_PUBLIC} ${_vendor}
    COMMENT "Copying the console front end and three.js")
  add_custom_target(nudge_console_web ALL DEPENDS ${NUDGE_CONSOLE_WEB_DIR}/index.html)
  add_dependencies(nudge_console nudge_console_web)
else()
  message(WARNING "console: web/console/node_modules/three missing (run scripts/setup.sh): "
                  "`nudge console` will serve no front end")
endif()
target_compile_definitions(nudge_console PUBLIC NUDGE_CONSOLE_BUILD_WEB_DIR="${NUDGE_CONSOLE_WEB_DIR}")
install(DIRECTORY ${NUDGE_CONSOLE_WEB_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nudge/console OPTIONAL)
if(NUDGE_CONSOLE_HAS_SESSION)
  target_compile_definitions(nudge_console PUBLIC NUDGE_CONSOLE_HAS_SESSION=1)
endif()
