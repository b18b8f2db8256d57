nudge_add_test(nudge_study_tests
  SOURCES test_protocol.cpp test_runner.cpp
  DEPS nudge::study
  LABELS study)
