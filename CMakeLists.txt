cmake_minimum_required(VERSION 3.22)
project(nudge VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Haptic shared-control robotic telemanipulation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NUDGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NUDGE_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(NUDGE_WITH_MUJOCO "Build the MuJoCo physics slave" ON)
option(NUDGE_WITH_DDS "Build the Cyclone DDS transport" ON)
option(NUDGE_WITH_REFERENCE_LIBS "Use ViSP and KDL in tests and benchmarks (never linked into the product)" ON)
option(NUDGE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
set(NUDGE_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address,undefined")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(NudgeModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)

# Modules in dependency order: each may use only the ones listed before it.
set(NUDGE_MODULES math config model control sim physics stats report study runtime devices net console)
foreach(m IN LISTS NUDGE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

add_subdirectory(apps/nudge)

if(NUDGE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(NUDGE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(NUDGE_BUILD_FUZZERS AND EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# find_package(nudge) support: dependencies of the modules that were built.
set(NUDGE_CONFIG_DEPENDENCIES "")
macro(nudge_config_dependency target call)
  if(TARGET ${target})
    string(APPEND NUDGE_CONFIG_DEPENDENCIES "${call}\n")
  endif()
endmacro()
nudge_config_dependency(nudge_model "find_dependency(urdfdom)")
nudge_config_dependency(nudge_stats "find_dependency(Boost 1.74)")
nudge_config_dependency(nudge_physics "find_dependency(mujoco)\nfind_dependency(OpenGL COMPONENTS EGL)\nfind_dependency(PNG)")
nudge_config_dependency(nudge_net "find_dependency(CycloneDDS)\nfind_dependency(OpenSSL)")
nudge_config_dependency(nudge_devices "find_package(SDL2 QUIET CONFIG)")
nudge_config_dependency(nudge_console "find_dependency(spdlog)")
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nudge/robots)
install(EXPORT nudgeTargets NAMESPACE nudge:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge)
configure_package_config_file(cmake/nudgeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nudgeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge)
