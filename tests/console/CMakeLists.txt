if(NOT TARGET nudge_console)
  return()
endif()
nudge_add_test(nudge_console_tests
  SOURCES test_protocol.cpp test_access.cpp test_study.cpp
  DEPS nudge::console nlohmann_json::nlohmann_json
  LABELS console)
