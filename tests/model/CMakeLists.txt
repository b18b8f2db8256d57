nudge_add_test(nudge_model_tests
  SOURCES test_model.cpp
  DEPS nudge::model
  LABELS model)
