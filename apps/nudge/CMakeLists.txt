# The `nudge` command-line program: one file per subcommand (cmd_*.cpp), each registering
# itself with the registry in command.hpp; main.cpp holds the conventions they share.
file(GLOB NUDGE_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)

# nudge --version: the project version and the commit (git describe at configure time; the
# configuration reruns when HEAD moves, so the string follows commits and checkouts).
set(NUDGE_GIT_DESCRIBE "")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE NUDGE_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE _git_rc)
  if(NOT _git_rc EQUAL 0)
    set(NUDGE_GIT_DESCRIBE "")
  endif()
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_git_dir AND EXISTS ${_git_dir}/logs/HEAD)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_git_dir}/logs/HEAD)
  endif()
endif()
if(NUDGE_GIT_DESCRIBE)
  set(NUDGE_VERSION_STRING "nudge ${PROJECT_VERSION} (git ${NUDGE_GIT_DESCRIBE})")
else()
  set(NUDGE_VERSION_STRING "nudge ${PROJECT_VERSION}")
endif()
set(NUDGE_VERSION_STRING "${NUDGE_VERSION_STRING}" PARENT_SCOPE)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/nudge_version.hpp
     CONTENT "#pragma once\n#define NUDGE_VERSION_STRING \"${NUDGE_VERSION_STRING}\"\n")

add_executable(nudge main.cpp ${NUDGE_COMMAND_SOURCES})
target_include_directories(nudge PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(nudge PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog nudge_warnings)
foreach(m IN LISTS NUDGE_MODULES)
  if(TARGET nudge_${m})
    target_link_libraries(nudge PRIVATE nudge::${m})
    string(TOUPPER ${m} M)
    target_compile_definitions(nudge PRIVATE NUDGE_HAVE_${M}=1)
  endif()
endforeach()
install(TARGETS nudge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Man pages (help2man, from each command's --help) and the bash completion (nudge
# completion), generated from the built program so they always match it.
set(NUDGE_CLI_DOCS_DIR ${CMAKE_BINARY_DIR}/share/nudge-cli CACHE INTERNAL "generated man pages and completion")
find_program(NUDGE_HELP2MAN help2man)
if(NOT NUDGE_HELP2MAN)
  message(STATUS "nudge: help2man not found (apt install help2man): no man pages")
endif()
add_custom_command(
  OUTPUT ${NUDGE_CLI_DOCS_DIR}/stamp
  COMMAND ${CMAKE_COMMAND} -DNUDGE=$<TARGET_FILE:nudge> -DHELP2MAN=${NUDGE_HELP2MAN}
          -DOUT=${NUDGE_CLI_DOCS_DIR} -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_docs.cmake
  DEPENDS nudge ${CMAKE_CURRENT_SOURCE_DIR}/cli_docs.cmake
  COMMENT "nudge: man pages and bash completion" VERBATIM)
add_custom_target(nudge_cli_docs ALL DEPENDS ${NUDGE_CLI_DOCS_DIR}/stamp)
install(DIRECTORY ${NUDGE_CLI_DOCS_DIR}/man1 DESTINATION ${CMAKE_INSTALL_MANDIR} OPTIONAL)
install(FILES ${NUDGE_CLI_DOCS_DIR}/completion/nudge DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        OPTIONAL)
