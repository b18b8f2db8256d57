# One Google Benchmark executable, nudge_benchmarks, from every bench_*.cpp here.
file(GLOB NUDGE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(nudge_benchmarks ${NUDGE_BENCH_SOURCES})
target_link_libraries(nudge_benchmarks PRIVATE benchmark::benchmark benchmark::benchmark_main nudge_warnings)
foreach(m IN ITEMS config model control sim physics stats report study runtime devices net console)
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
