# The `nudge` command-line program: one file per subcommand (cmd_*.cpp), each registering
# itself with the registry in command.hpp.
file(GLOB NUDGE_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(nudge main.cpp ${NUDGE_COMMAND_SOURCES})
target_link_libraries(nudge PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json nudge_warnings)
foreach(m IN ITEMS config model control sim physics stats report study sweep runtime devices net console)
  if(TARGET nudge_${m})
    target_link_libraries(nudge PRIVATE nudge::${m})
    string(TOUPPER ${m} M)
    target_compile_definitions(nudge PRIVATE NUDGE_HAVE_${M}=1)
  endif()
endforeach()
install(TARGETS nudge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
