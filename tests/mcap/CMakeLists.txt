# MCAP writer, recorder and ROS 2 channels. The read-back tests run the independent reader
# tests/mcap/reader/read_mcap.mjs (@mcap/core, @foxglove/rosmsg2-serialization, installed by scripts/setup.sh: npm ci in the
# folders of scripts/npm-dirs.txt); without node or those packages they are skipped, with a
# message here and in the test output.
if(NOT TARGET nudge_mcap)
  return()
endif()
find_program(NUDGE_NODE node)
set(_mcap_reader_defs "")
if(NUDGE_NODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reader/node_modules/@mcap/core/package.json
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reader/node_modules/@foxglove/rosmsg2-serialization/package.json)
  set(_mcap_reader_defs NUDGE_NODE_EXECUTABLE="${NUDGE_NODE}"
                        NUDGE_MCAP_READER="${CMAKE_CURRENT_SOURCE_DIR}/reader/read_mcap.mjs")
else()
  message(STATUS "mcap: read-back tests skipped (needs node and npm ci in tests/mcap/reader: scripts/setup.sh)")
endif()
nudge_add_test(nudge_mcap_tests
  SOURCES test_writer.cpp test_recorder.cpp test_ros2_channels.cpp test_node_fill.cpp
  DEPS nudge::mcap nlohmann_json::nlohmann_json
  LABELS mcap)
target_compile_definitions(nudge_mcap_tests PRIVATE ${_mcap_reader_defs})
# Its own executable: alloc_counter.hpp replaces operator new and malloc program-wide.
nudge_add_test(nudge_mcap_alloc_tests
  SOURCES test_recorder_no_alloc.cpp
  DEPS nudge::mcap nlohmann_json::nlohmann_json
  LABELS mcap)
# `nudge loop --record` end to end (the CLI, the loop, the recorder, the reader).
if(TARGET nudge)
  nudge_add_test(nudge_mcap_cli_tests
    SOURCES test_loop_record.cpp test_export.cpp test_trial_record.cpp test_net_record.cpp test_console_record.cpp
    DEPS nudge::mcap nlohmann_json::nlohmann_json
    LABELS mcap)
  target_compile_definitions(nudge_mcap_cli_tests PRIVATE ${_mcap_reader_defs} NUDGE_BINARY="$<TARGET_FILE:nudge>")
  add_dependencies(nudge_mcap_cli_tests nudge)
endif()
