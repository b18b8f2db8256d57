# The slave-side assembly point: backend name + robot + scene -> slave + its extra costs.
set(_slaves_sources slaves.cpp)
set(_slaves_deps nudge::sim nudge::hw nudge::control)
if(TARGET nudge_physics)
  list(APPEND _slaves_sources physics_scene.cpp)
  list(APPEND _slaves_deps nudge::physics)
endif()
nudge_add_module(slaves
  SOURCES ${_slaves_sources}
  PUBLIC_DEPS ${_slaves_deps})
if(TARGET nudge_physics)
  target_compile_definitions(nudge_slaves PRIVATE NUDGE_SLAVES_HAVE_PHYSICS=1)
  target_compile_definitions(nudge_slaves INTERFACE NUDGE_SLAVES_HAVE_PHYSICS=1)
endif()
