# Header-only math vocabulary.
add_library(nudge_math INTERFACE)
add_library(nudge::math ALIAS nudge_math)
set_target_properties(nudge_math PROPERTIES EXPORT_NAME math)
target_include_directories(nudge_math INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(nudge_math INTERFACE cxx_std_20)
target_link_libraries(nudge_math INTERFACE Eigen3::Eigen)
install(TARGETS nudge_math EXPORT nudgeTargets)
