# Browser operator console: HTTP + WebSocket server, protocol, study protocol.
find_path(NUDGE_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(NUDGE_ASIO_INCLUDE asio.hpp REQUIRED)
find_package(Threads REQUIRED)

nudge_add_module(console
  SOURCES protocol.cpp access.cpp server.cpp
  PUBLIC_DEPS nudge::control
  PRIVATE_DEPS nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)
target_include_directories(nudge_console SYSTEM PRIVATE ${NUDGE_WEBSOCKETPP_INCLUDE} ${NUDGE_ASIO_INCLUDE})
target_compile_definitions(nudge_console PRIVATE ASIO_STANDALONE)
# websocketpp 0.8's headers use template-ids on constructors, which C++20 forbids: this one
# translation unit (it includes only C++17-clean nudge headers) is compiled as C++17.
set_source_files_properties(server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
