# A project outside nudge that finds the installed package and links its libraries: the
# check that find_package(nudge) works for a user (tests/package/CMakeLists.txt runs it).
cmake_minimum_required(VERSION 3.20)
project(nudge_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(nudge REQUIRED)
add_executable(nudge_consumer main.cpp)
target_link_libraries(nudge_consumer PRIVATE nudge::sim nudge::stats)
foreach(optional physics net console devices study)
  if(TARGET nudge::${optional})
    target_link_libraries(nudge_consumer PRIVATE nudge::${optional})
  endif()
endforeach()
