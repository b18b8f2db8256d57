# One Google Benchmark executable, nudge_benchmarks, from every bench_*.cpp here.
file(GLOB NUDGE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(nudge_benchmarks ${NUDGE_BENCH_SOURCES})
target_link_libraries(nudge_benchmarks PRIVATE benchmark::benchmark benchmark::benchmark_main nudge_warnings)
foreach(m IN ITEMS config model control sim physics stats report study sweep runtime devices net console)
  if(TARGET nudge_${m})
    target_link_libraries(nudge_benchmarks PRIVATE nudge::${m})
    string(TOUPPER ${m} M)
    target_compile_definitions(nudge_benchmarks PRIVATE NUDGE_HAVE_${M}=1)
  endif()
endforeach()
target_compile_definitions(nudge_benchmarks PRIVATE NUDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Robot model (owner: model): optional Orocos KDL case in bench_model.cpp, for scale only.
# KDL is linked to nudge_benchmarks only, never to a nudge library.
if(TARGET nudge_benchmarks AND NUDGE_WITH_REFERENCE_LIBS)
  find_package(orocos_kdl QUIET)
  find_library(NUDGE_KDL_PARSER_LIB kdl_parser)
  find_path(NUDGE_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
  find_package(urdfdom QUIET)
  if(orocos_kdl_FOUND AND NUDGE_KDL_PARSER_LIB AND NUDGE_KDL_PARSER_INCLUDE AND urdfdom_FOUND)
    target_link_libraries(nudge_benchmarks PRIVATE ${NUDGE_KDL_PARSER_LIB} ${orocos_kdl_LIBRARIES}
                          urdfdom::urdfdom_model tinyxml tinyxml2)
    target_include_directories(nudge_benchmarks PRIVATE ${NUDGE_KDL_PARSER_INCLUDE} ${orocos_kdl_INCLUDE_DIRS})
    target_compile_definitions(nudge_benchmarks PRIVATE NUDGE_BENCH_KDL=1)
  endif()
endif()

# Anchors (owner: hardening): bench_anchors.cpp's KDL and ViSP variants of the shared-control
# tick. Benchmark-only: ViSP is GPL and never linked into a nudge library. ViSP 3.5's headers
# need C++17, so its half lives in anchors_visp.cpp (an object library built as C++17).
if(TARGET nudge_benchmarks AND NUDGE_WITH_REFERENCE_LIBS)
  find_package(orocos_kdl QUIET)
  if(orocos_kdl_FOUND)
    target_include_directories(nudge_benchmarks PRIVATE ${orocos_kdl_INCLUDE_DIRS})
    target_link_libraries(nudge_benchmarks PRIVATE ${orocos_kdl_LIBRARIES})
    target_compile_definitions(nudge_benchmarks PRIVATE NUDGE_BENCH_ANCHOR_KDL=1)
  endif()
  find_package(VISP QUIET COMPONENTS visp_core visp_robot)
  if(VISP_FOUND)
    add_library(nudge_bench_anchors_visp OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/anchors_visp.cpp)
    set_target_properties(nudge_bench_anchors_visp PROPERTIES CXX_STANDARD 17)
    target_link_libraries(nudge_bench_anchors_visp PUBLIC visp_core visp_robot)
    target_link_libraries(nudge_benchmarks PRIVATE nudge_bench_anchors_visp)
    target_compile_definitions(nudge_benchmarks PRIVATE NUDGE_BENCH_ANCHOR_VISP=1)
  endif()
endif()
