# Two network namespaces joined by a veth pair (root only; skipped with 77 otherwise).
if(NOT TARGET nudge_net OR NOT TARGET nudge)
  return()
endif()
set(_netdelay "")
if(TARGET netdelay)
  set(_netdelay $<TARGET_FILE:netdelay>)
endif()
foreach(mode IN ITEMS trial cut latency)
  add_test(NAME netns_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_pair.sh $<TARGET_FILE:nudge> "${_netdelay}" ${mode})
  set_tests_properties(netns_${mode} PROPERTIES LABELS netns SKIP_RETURN_CODE 77 TIMEOUT 90 RUN_SERIAL TRUE)
endforeach()
