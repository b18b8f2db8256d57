# Shared build settings for nudge modules, tests and benchmarks.
include(GNUInstallDirs)

add_library(nudge_warnings INTERFACE)
target_compile_options(nudge_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
install(TARGETS nudge_warnings EXPORT nudgeTargets COMPONENT dev)

if(NUDGE_SANITIZE)
  add_compile_options(-fsanitize=${NUDGE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${NUDGE_SANITIZE})
endif()

# nudge_add_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines the library nudge_<NAME>, alias nudge::<NAME>, exported as nudge::<NAME>.
function(nudge_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(nudge_${name} ${M_SOURCES})
  add_library(nudge::${name} ALIAS nudge_${name})
  set_target_properties(nudge_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(nudge_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(nudge_${name} PUBLIC cxx_std_20)
  target_link_libraries(nudge_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} nudge_warnings)
  # Neither flag changes a result: nudge never reads errno after a math call, so sqrt can
  # be one instruction; and no one interposes nudge's own functions (PIC code otherwise
  # may not inline a global function into another in the same file). Private: not
  # imposed on a program that links nudge.
  target_compile_options(nudge_${name} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno -fno-semantic-interposition>)
  # Public: a program built for another target would lay out Eigen's fixed-size types with
  # another alignment than nudge's libraries (a crash, not an error message).
  if(NUDGE_ARCH)
    target_compile_options(nudge_${name} PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-march=${NUDGE_ARCH}>)
  endif()
  install(TARGETS nudge_${name} EXPORT nudgeTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
endfunction()

# nudge_add_test(NAME SOURCES ... DEPS ... [LABELS ...])
# One GoogleTest executable; its tests are discovered into ctest.
function(nudge_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gmock GTest::gtest_main nudge_warnings)
  target_compile_definitions(${name} PRIVATE
    NUDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Shared test doubles: #include "support/fakes.hpp".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()
