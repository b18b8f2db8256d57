# A DDS peer on the nudge topics for tests and attack drills (tests/net, tests/netns).
add_executable(ddspeer ddspeer.cpp)
target_link_libraries(ddspeer PRIVATE nudge::net CycloneDDS::ddsc nudge_warnings)
target_include_directories(ddspeer PRIVATE ${PROJECT_SOURCE_DIR}/src/net ${PROJECT_BINARY_DIR}/src/net)
