# Hardware-interface layer (header-only): the Slave, MasterDevice and ObjectPoseSource
# interfaces and their state/command/sample types. Every backend implements one of them.
add_library(nudge_hw INTERFACE)
add_library(nudge::hw ALIAS nudge_hw)
set_target_properties(nudge_hw PROPERTIES EXPORT_NAME hw)
target_link_libraries(nudge_hw INTERFACE nudge::math)
install(TARGETS nudge_hw EXPORT nudgeTargets)
