# Master-device backends. The SpaceMouse (libspnav) and game-controller (SDL2) backends are
# built when their libraries are found; vendor haptic adapters only where the vendor SDK is
# installed (docs/devices.md).
set(_dev_sources devices.cpp options.cpp)
set(_dev_private nudge::runtime)

find_path(NUDGE_SPNAV_INCLUDE spnav.h)
find_library(NUDGE_SPNAV_LIB spnav)
if(NUDGE_SPNAV_INCLUDE AND NUDGE_SPNAV_LIB)
  list(APPEND _dev_sources spacemouse.cpp)
  set(_have_spnav 1)
else()
  set(_have_spnav 0)
endif()

find_package(SDL2 QUIET CONFIG)
if(TARGET SDL2::SDL2)
  list(APPEND _dev_sources gamepad.cpp)
  set(_have_sdl2 1)
else()
  set(_have_sdl2 0)
endif()

# Haption Virtuose (VirtuoseAPI) and Force Dimension (DHD SDK): compiled only when found.
find_path(NUDGE_VIRTUOSE_INCLUDE VirtuoseAPI.h PATHS ENV VIRTUOSE_SDK_DIR PATH_SUFFIXES include)
find_library(NUDGE_VIRTUOSE_LIB NAMES virtuose VirtuoseAPI PATHS ENV VIRTUOSE_SDK_DIR PATH_SUFFIXES lib)
find_path(NUDGE_DHD_INCLUDE dhdc.h PATHS ENV FORCEDIMENSION_SDK_DIR PATH_SUFFIXES include)
find_library(NUDGE_DHD_LIB NAMES dhd PATHS ENV FORCEDIMENSION_SDK_DIR PATH_SUFFIXES lib lib/release/lin-x86_64-gcc)
set(_have_virtuose 0)
set(_have_dhd 0)
if(NUDGE_VIRTUOSE_INCLUDE AND NUDGE_VIRTUOSE_LIB)
  list(APPEND _dev_sources vendor/virtuose_device.cpp)
  set(_have_virtuose 1)
endif()
if(NUDGE_DHD_INCLUDE AND NUDGE_DHD_LIB)
  list(APPEND _dev_sources vendor/dhd_device.cpp)
  set(_have_dhd 1)
endif()

# The simulated operator as the hand on the simulated master (needs the sim module).
set(_dev_public nudge::runtime nudge::control)
if(TARGET nudge_sim)
  list(APPEND _dev_sources sim_operator.cpp)
  list(APPEND _dev_public nudge::sim)
endif()

# A ROS 2 haptic device driver over DDS (src/ros2: Ros2Device); devices depends on ros2, never
# the reverse (ros2 comes first in NUDGE_MODULES).
set(_have_ros2 0)
if(TARGET nudge_ros2)
  list(APPEND _dev_private nudge::ros2)
  set(_have_ros2 1)
endif()

nudge_add_module(devices
  SOURCES ${_dev_sources}
  PUBLIC_DEPS ${_dev_public}
  PRIVATE_DEPS ${_dev_private})
target_compile_definitions(nudge_devices PRIVATE
  NUDGE_DEVICES_HAVE_SPNAV=${_have_spnav} NUDGE_DEVICES_HAVE_SDL2=${_have_sdl2}
  NUDGE_DEVICES_HAVE_VIRTUOSE=${_have_virtuose} NUDGE_DEVICES_HAVE_DHD=${_have_dhd}
  NUDGE_DEVICES_HAVE_ROS2=${_have_ros2})
target_compile_definitions(nudge_devices INTERFACE
  NUDGE_DEVICES_HAVE_SPNAV=${_have_spnav} NUDGE_DEVICES_HAVE_SDL2=${_have_sdl2})
if(_have_spnav)
  target_include_directories(nudge_devices PRIVATE ${NUDGE_SPNAV_INCLUDE})
  target_link_libraries(nudge_devices PRIVATE ${NUDGE_SPNAV_LIB})
endif()
if(_have_sdl2)
  target_link_libraries(nudge_devices PRIVATE SDL2::SDL2)
endif()
if(_have_virtuose)
  target_include_directories(nudge_devices PRIVATE ${NUDGE_VIRTUOSE_INCLUDE})
  target_link_libraries(nudge_devices PRIVATE ${NUDGE_VIRTUOSE_LIB})
endif()
if(_have_dhd)
  target_include_directories(nudge_devices PRIVATE ${NUDGE_DHD_INCLUDE})
  target_link_libraries(nudge_devices PRIVATE ${NUDGE_DHD_LIB})
endif()
