# The virtual study (runner.cpp, protocol, ratings) and the MCAP export of its trial logs
# (mcap_export.cpp: also used by `nudge trial --record`).
find_package(Threads REQUIRED)
nudge_add_module(study
  SOURCES folder.cpp options.cpp protocol.cpp ratings.cpp runner.cpp mcap_export.cpp
  PUBLIC_DEPS nudge::sim nudge::mcap nlohmann_json::nlohmann_json
  PRIVATE_DEPS nudge::util nudge::slaves nudge::stats nudge::report Threads::Threads)
if(TARGET nudge_physics)
  target_link_libraries(nudge_study PRIVATE nudge::physics)
  target_compile_definitions(nudge_study PRIVATE NUDGE_STUDY_HAVE_PHYSICS=1)
endif()
