nudge_add_test(nudge_devices_tests
  SOURCES test_devices.cpp
  DEPS nudge::devices nudge::runtime
  LABELS devices)
if(TARGET nudge_devices)
  get_target_property(_dev_src nudge_devices SOURCES)
  if("spacemouse.cpp" IN_LIST _dev_src)
    nudge_add_test(nudge_devices_spacemouse_tests
      SOURCES test_spacemouse.cpp
      DEPS nudge::devices
      LABELS devices)
  endif()
  if("gamepad.cpp" IN_LIST _dev_src)
    find_package(SDL2 REQUIRED CONFIG)
    nudge_add_test(nudge_devices_gamepad_tests
      SOURCES test_gamepad.cpp
      DEPS nudge::devices SDL2::SDL2
      LABELS devices)
  endif()
endif()
if(TARGET nudge_devices AND TARGET nudge_sim)
  get_target_property(_dev_src2 nudge_devices SOURCES)
  if("sim_operator.cpp" IN_LIST _dev_src2)
    nudge_add_test(nudge_devices_sim_operator_tests
      SOURCES test_sim_operator.cpp
      DEPS nudge::devices nudge::sim nudge::runtime
      LABELS devices)
  endif()
endif()
