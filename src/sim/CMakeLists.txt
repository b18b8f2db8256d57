nudge_add_module(sim
  SOURCES scene.cpp kinematic_slave.cpp operator.cpp trial.cpp
  PUBLIC_DEPS nudge::control nudge::model nudge::config
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
