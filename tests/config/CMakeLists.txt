nudge_add_test(nudge_config_tests
  SOURCES test_reader.cpp test_defaults.cpp test_bounds.cpp
  DEPS nudge::sim
  LABELS config)
# The runtime section's bounds too, when the runtime module is built.
if(TARGET nudge_runtime)
  target_link_libraries(nudge_config_tests PRIVATE nudge::runtime)
  target_compile_definitions(nudge_config_tests PRIVATE NUDGE_TEST_HAVE_RUNTIME=1)
endif()
