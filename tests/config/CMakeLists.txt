nudge_add_test(nudge_config_tests
  SOURCES test_reader.cpp test_defaults.cpp
  DEPS nudge::sim
  LABELS config)
