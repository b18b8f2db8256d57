# Robot-model tests. The reference libraries (ViSP, KDL) are used only here, never linked
# into a nudge library; their tests are built when NUDGE_WITH_REFERENCE_LIBS is ON and the
# library is found.
nudge_add_test(nudge_model_tests
  SOURCES test_model.cpp test_viper_reference.cpp test_urdf.cpp
  DEPS nudge::model nlohmann_json::nlohmann_json
  LABELS model)

# `nudge kinematics` end to end: runs the built binary.
if(TARGET nudge)
  nudge_add_test(nudge_model_cli_tests
    SOURCES test_cmd_kinematics.cpp
    DEPS nudge::model nlohmann_json::nlohmann_json
    LABELS model)
  target_compile_definitions(nudge_model_cli_tests PRIVATE NUDGE_BINARY="$<TARGET_FILE:nudge>")
  add_dependencies(nudge_model_cli_tests nudge)
endif()

if(NUDGE_WITH_REFERENCE_LIBS)
  # ViSP 3.5's headers do not compile as C++20, so ViSP is wrapped in a small C++17
  # object library with a plain-double interface (visp_viper850.hpp).
  find_package(VISP QUIET COMPONENTS visp_core visp_robot)
  if(VISP_FOUND)
    # Regenerates tests/fixtures/model/viper850_visp.json:
    #   ninja nudge_gen_viper_reference && ./nudge_gen_viper_reference tests/fixtures/model/viper850_visp.json
    add_executable(nudge_gen_viper_reference ${PROJECT_SOURCE_DIR}/tests/fixtures/model/gen_viper850_reference.cpp)
    set_target_properties(nudge_gen_viper_reference PROPERTIES CXX_STANDARD 17)
    target_link_libraries(nudge_gen_viper_reference PRIVATE visp_core visp_robot nlohmann_json::nlohmann_json)

    add_library(nudge_visp_viper850_ref OBJECT visp_viper850.cpp)
    set_target_properties(nudge_visp_viper850_ref PROPERTIES CXX_STANDARD 17)
    target_link_libraries(nudge_visp_viper850_ref PUBLIC visp_core visp_robot)
    nudge_add_test(nudge_model_visp_tests
      SOURCES test_viper_visp.cpp
      DEPS nudge::model nudge_visp_viper850_ref
      LABELS model)
  endif()

  # KDL: orocos-kdl (CMake config) + kdl_parser (its CMake config wants ROS's catkin, so
  # the library and header are found directly).
  find_package(orocos_kdl QUIET)
  find_library(NUDGE_KDL_PARSER_LIB kdl_parser)
  find_path(NUDGE_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
  find_package(urdfdom QUIET)
  if(orocos_kdl_FOUND AND NUDGE_KDL_PARSER_LIB AND NUDGE_KDL_PARSER_INCLUDE AND urdfdom_FOUND)
    nudge_add_test(nudge_model_kdl_tests
      SOURCES test_urdf_kdl.cpp
      DEPS nudge::model ${NUDGE_KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model tinyxml tinyxml2
      LABELS model)
    target_include_directories(nudge_model_kdl_tests PRIVATE ${NUDGE_KDL_PARSER_INCLUDE} ${orocos_kdl_INCLUDE_DIRS})
  endif()
endif()
