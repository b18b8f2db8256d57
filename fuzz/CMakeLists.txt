# libFuzzer targets (clang only; fuzz/run.sh configures build-fuzz/ with clang-14).
# Each fuzz_*.cpp defines nudge_fuzz_<name>() and, with NUDGE_LIBFUZZER, the libFuzzer
# entry point. The libraries they link are instrumented through the flags run.sh passes
# (-fsanitize=fuzzer-no-link plus NUDGE_SANITIZE=address,undefined); only the targets
# themselves link -fsanitize=fuzzer. `ninja nudge_fuzzers` builds them and nothing else.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "fuzz: libFuzzer needs clang (CXX=clang++-14); no fuzz targets")
  return()
endif()

add_custom_target(nudge_fuzzers)
set(NUDGE_FUZZ_TARGETS "" CACHE INTERNAL "")

# nudge_add_fuzzer(NAME SOURCE DEPS... [DEFINE X])
function(nudge_add_fuzzer name source)
  cmake_parse_arguments(F "" "" "DEPS;DEFINE" ${ARGN})
  foreach(dep IN LISTS F_DEPS)
    string(REPLACE "nudge::" "nudge_" t ${dep})
    if(NOT TARGET ${t})
      message(STATUS "fuzz: ${name} skipped (${dep} not built)")
      return()
    endif()
  endforeach()
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${F_DEPS} nudge_warnings)
  target_compile_definitions(fuzz_${name} PRIVATE NUDGE_LIBFUZZER=1 ${F_DEFINE})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(nudge_fuzzers fuzz_${name})
  set(NUDGE_FUZZ_TARGETS ${NUDGE_FUZZ_TARGETS} ${name} CACHE INTERNAL "")
endfunction()

nudge_add_fuzzer(trial_config fuzz_trial_config.cpp DEPS nudge::sim)
nudge_add_fuzzer(control_settings fuzz_control_settings.cpp DEPS nudge::control)
nudge_add_fuzzer(urdf fuzz_urdf.cpp DEPS nudge::model)
# The study CSV readers, then analyze() on every accepted trials file.
if(TARGET nudge_stats)
  foreach(t trials likert preferences design)
    nudge_add_fuzzer(stats_${t} fuzz_stats_csv.cpp DEPS nudge::stats nudge::config
                     DEFINE NUDGE_FUZZ_STATS_TARGET=nudge_fuzz_stats_${t})
  endforeach()
endif()
nudge_add_fuzzer(net_link fuzz_net_link.cpp DEPS nudge::net nudge::sim)
# One commander: the session and sequence logic alone (StreamReceiver, CommandGate).
nudge_add_fuzzer(net_session fuzz_net_session.cpp DEPS nudge::net)
# Raw CDR through Cyclone's deserializer: needs the internal wire header and the generated
# nudge_msgs types (generated from ros2/nudge_msgs).
nudge_add_fuzzer(net_cdr fuzz_net_cdr.cpp DEPS nudge::net)
if(TARGET fuzz_net_cdr)
  find_package(CycloneDDS REQUIRED)  # imported targets are directory-scoped
  target_include_directories(fuzz_net_cdr PRIVATE ${PROJECT_SOURCE_DIR}/src/net ${PROJECT_BINARY_DIR}/src/net)
  target_link_libraries(fuzz_net_cdr PRIVATE CycloneDDS::ddsc)
endif()
nudge_add_fuzzer(console_protocol fuzz_console_protocol.cpp DEPS nudge::console)

# Regression replay with the fuzz binaries themselves (the GoogleTest replay in tests/faults
# does the same in the ordinary builds).
if(NUDGE_BUILD_TESTS)
  foreach(name IN LISTS NUDGE_FUZZ_TARGETS)
    foreach(dir corpus regressions)
      if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
        add_test(NAME fuzz_replay_${dir}_${name}
                 COMMAND fuzz_${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${name})
        set_tests_properties(fuzz_replay_${dir}_${name} PROPERTIES LABELS "fuzz")
      endif()
    endforeach()
  endforeach()
endif()
