find_package(Boost 1.74 REQUIRED)
nudge_add_test(nudge_stats_tests
  SOURCES test_reference.cpp test_hypothesis.cpp test_input.cpp test_design.cpp test_format.cpp
  DEPS nudge::stats nudge::config nlohmann_json::nlohmann_json Boost::headers
  LABELS stats)

# End-to-end test of `nudge analyze` (needs the nudge executable, which links every module).
if(TARGET nudge)
  nudge_add_test(nudge_stats_cli_tests
    SOURCES test_cli.cpp
    DEPS nudge::stats nlohmann_json::nlohmann_json
    LABELS stats)
  add_dependencies(nudge_stats_cli_tests nudge)
  target_compile_definitions(nudge_stats_cli_tests PRIVATE NUDGE_EXE="$<TARGET_FILE:nudge>")
endif()
