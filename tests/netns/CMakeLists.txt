# Two network namespaces joined by a veth pair (root only; skipped with 77 otherwise).
if(NOT TARGET nudge_net OR NOT TARGET nudge)
  return()
endif()
set(_netdelay "")
if(TARGET netdelay)
  set(_netdelay $<TARGET_FILE:netdelay>)
endif()
# The pair runs with DDS Security (keys made for the run); latency measures plain and secured
# in the same run; outsiders: a secured pair while an unauthenticated participant, a master of
# another lab's CA, an observer and a master of another cell try (they get and move nothing);
# attacks: an unsecured pair (the link logic alone) against a session copy with a 10^9
# sequence jump, forged 30 N states and a second master.
set(_ddspeer "")
if(TARGET ddspeer)
  set(_ddspeer $<TARGET_FILE:ddspeer>)
endif()
foreach(mode IN ITEMS trial cut latency outsiders attacks)
  add_test(NAME netns_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_pair.sh $<TARGET_FILE:nudge> "${_netdelay}" ${mode})
  set_tests_properties(netns_${mode} PROPERTIES LABELS netns SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE
                       ENVIRONMENT "NUDGE_DDSPEER=${_ddspeer}")
endforeach()
