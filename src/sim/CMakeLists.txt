nudge_add_module(sim
  SOURCES scene.cpp robot.cpp camera.cpp kinematic_slave.cpp population.cpp operator.cpp trial_config.cpp trial.cpp trial_io.cpp
  PUBLIC_DEPS nudge::hw nudge::control nudge::model nudge::config
  PRIVATE_DEPS nudge::util nlohmann_json::nlohmann_json)
