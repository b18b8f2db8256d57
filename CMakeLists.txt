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
# Empty: the compiler's default target (any x86-64). E.g. x86-64-v3 (AVX2, FMA) runs studies
# about 20 % faster (docs/performance.md) with other bits in the results; exported with the
# targets, since Eigen's alignment and so the ABI of nudge's types depend on it.
set(NUDGE_ARCH "" CACHE STRING "CPU target for -march, e.g. x86-64-v3; empty: portable")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
# Install components: "runtime" (the program and what it reads: package nudge) unless a rule
# says "dev" (headers, static libraries, CMake package: package nudge-dev).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME runtime)
include(NudgeModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)

# Modules in dependency order: each may use only the ones listed before it.
set(NUDGE_MODULES math util hw config model control sim physics runtime mcap net ros2 slaves stats report study sweep devices console)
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
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
install(DIRECTORY robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nudge/robots COMPONENT runtime)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nudge/configs COMPONENT runtime)
# The link's message types as a ROS 2 interface package, for a lab's ROS 2 workspace (docs/ros2.md).
install(DIRECTORY ros2/nudge_msgs DESTINATION ${CMAKE_INSTALL_DATADIR}/nudge/ros2 COMPONENT runtime)
install(FILES LICENSE THIRD_PARTY_NOTICES README.md CHANGELOG.md CITATION.cff
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(EXPORT nudgeTargets NAMESPACE nudge:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge COMPONENT dev)
configure_package_config_file(cmake/nudgeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nudgeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/nudgeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nudge COMPONENT dev)

# Debian packages (cd build && cpack -G DEB; tests/package checks them): nudge (the program,
# configs, robots, web assets, man pages, completion; Depends from dpkg-shlibdeps) and
# nudge-dev (headers, static libraries, the CMake package; Depends: the -dev packages that
# nudgeConfig.cmake finds for the modules that were built).
set(NUDGE_DEB_DEV_DEPENDS "libeigen3-dev, libyaml-cpp-dev, nlohmann-json3-dev, libfmt-dev")
macro(nudge_deb_dependency target packages)
  if(TARGET ${target})
    string(APPEND NUDGE_DEB_DEV_DEPENDS ", ${packages}")
  endif()
endmacro()
nudge_deb_dependency(nudge_model "liburdfdom-dev")
nudge_deb_dependency(nudge_stats "libboost-math-dev, libcsv-dev")
nudge_deb_dependency(nudge_mcap "libzstd-dev, liblz4-dev")
nudge_deb_dependency(nudge_physics "libmujoco-dev, libqhull-dev, libegl-dev, libpng-dev")
nudge_deb_dependency(nudge_net "cyclonedds-dev")
if(TARGET nudge_devices)
  get_target_property(_dev_defs nudge_devices INTERFACE_COMPILE_DEFINITIONS)
  if("NUDGE_DEVICES_HAVE_SPNAV=1" IN_LIST _dev_defs)
    string(APPEND NUDGE_DEB_DEV_DEPENDS ", libspnav-dev")
  endif()
  if("NUDGE_DEVICES_HAVE_SDL2=1" IN_LIST _dev_defs)
    string(APPEND NUDGE_DEB_DEV_DEPENDS ", libsdl2-dev")
  endif()
endif()
nudge_deb_dependency(nudge_console "libspdlog-dev")
set(CPACK_PACKAGE_NAME nudge)
set(CPACK_PACKAGE_VENDOR "the nudge developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "the nudge developers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)  # fast to build in CI; the package is small
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME nudge)
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "Haptic shared-control robotic telemanipulation
 The nudge program: virtual studies with simulated operators (nudge study, analyze,
 report), the 1 kHz real-time loop with master devices, master and slave over Cyclone
 DDS, and a browser operator console. node (nodejs) renders the report's SVG figures.")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "nodejs, libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SUGGESTS "spacenavd")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME nudge-dev)
set(CPACK_DEBIAN_DEV_DESCRIPTION "Haptic shared-control robotic telemanipulation (development files)
 Headers, static libraries and the CMake package of nudge: find_package(nudge) and
 target_link_libraries(app PRIVATE nudge::control).")
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "nudge (= ${PROJECT_VERSION}), ${NUDGE_DEB_DEV_DEPENDS}")
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
include(CPack)
