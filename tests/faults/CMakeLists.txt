# Fault injection, adversarial operator, fuzz-input replay and kill -9 during a study
# (docs/hardening.md).
if(NOT (TARGET nudge_sim AND TARGET nudge_runtime))
  message(STATUS "faults: sim/runtime not built: fault tests skipped")
  return()
endif()

nudge_add_test(nudge_faults_tests
  SOURCES test_faults.cpp test_console_faults.cpp test_model_faults.cpp
  DEPS nudge::sim nudge::runtime nudge::model
  LABELS faults)
if(TARGET nudge_console)
  target_link_libraries(nudge_faults_tests PRIVATE nudge::console)
  target_compile_definitions(nudge_faults_tests PRIVATE NUDGE_FAULTS_HAVE_CONSOLE=1)
endif()

# Default: a short run (60 trials); the `slow` ctest below runs 2000.
nudge_add_test(nudge_faults_adversarial
  SOURCES test_adversarial.cpp
  DEPS nudge::sim
  LABELS faults)
add_test(NAME faults_adversarial_2000
         COMMAND nudge_faults_adversarial --gtest_filter=Adversarial.*)
set_tests_properties(faults_adversarial_2000 PROPERTIES
  ENVIRONMENT "NUDGE_ADVERSARIAL_TRIALS=2000"
  LABELS "faults;slow" TIMEOUT 300)

# Every seed option of the CLI refuses negative, non-numeric and out-of-range values.
if(TARGET nudge)
  add_test(NAME cli_seed_checks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_seeds.sh $<TARGET_FILE:nudge>)
  set_tests_properties(cli_seed_checks PROPERTIES LABELS faults TIMEOUT 120)
endif()

# Hostile inputs through the real commands (issue 17): self-referencing YAML aliases, a
# billion-laughs file, settings of 1e9, NaN/Inf options, a study record edited to 1e308.
if(TARGET nudge)
  add_test(NAME cli_hostile_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile_inputs.sh $<TARGET_FILE:nudge>)
  set_tests_properties(cli_hostile_inputs PROPERTIES LABELS faults TIMEOUT 180)
endif()

# The fuzz targets' entry functions, without libFuzzer, over the committed inputs.
set(_fuzz ${PROJECT_SOURCE_DIR}/fuzz)
set(_replay_sources test_fuzz_replay.cpp ${_fuzz}/fuzz_trial_config.cpp ${_fuzz}/fuzz_control_settings.cpp
                    ${_fuzz}/fuzz_urdf.cpp ${_fuzz}/fuzz_stats_csv.cpp)
set(_replay_deps nudge::sim nudge::model nudge::control)
if(TARGET nudge_stats)
  list(APPEND _replay_deps nudge::stats)
  if(TARGET nudge_net)
    list(APPEND _replay_sources ${_fuzz}/fuzz_net_link.cpp ${_fuzz}/fuzz_net_cdr.cpp ${_fuzz}/fuzz_net_session.cpp)
    list(APPEND _replay_deps nudge::net)
  endif()
  if(TARGET nudge_console)
    list(APPEND _replay_sources ${_fuzz}/fuzz_console_protocol.cpp)
    list(APPEND _replay_deps nudge::console)
  endif()
  nudge_add_test(nudge_fuzz_replay
    SOURCES ${_replay_sources}
    DEPS ${_replay_deps}
    LABELS faults)
  target_include_directories(nudge_fuzz_replay PRIVATE ${_fuzz})
  if(TARGET nudge_net)
    # fuzz_net_cdr decodes raw CDR with Cyclone's sertype and the net module's internal wire header.
    find_package(CycloneDDS REQUIRED)
    target_include_directories(nudge_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR}/src/net ${PROJECT_BINARY_DIR}/src/net)
    target_link_libraries(nudge_fuzz_replay PRIVATE CycloneDDS::ddsc)
    target_compile_definitions(nudge_fuzz_replay PRIVATE NUDGE_FAULTS_HAVE_NET=1)
  endif()
  if(TARGET nudge_console)
    target_compile_definitions(nudge_fuzz_replay PRIVATE NUDGE_FAULTS_HAVE_CONSOLE=1)
  endif()
endif()

# kill -9 during `nudge study`, then --resume (needs the study module in the CLI).
if(TARGET nudge_study)
  add_test(NAME faults_study_kill9
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_kill.sh $<TARGET_FILE:nudge>
                   ${CMAKE_CURRENT_BINARY_DIR}/study_kill 4)
  set_tests_properties(faults_study_kill9 PROPERTIES LABELS "faults" TIMEOUT 120)
endif()
