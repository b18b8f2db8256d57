# Statistics of within-subject user studies (paper Sect. III-D and any fully crossed design).
# libcsv tokenises the CSV files; yaml-cpp (through the config module's error type) reads
# design files.
find_package(Boost 1.74 REQUIRED)
find_path(LIBCSV_INCLUDE_DIR csv.h REQUIRED)
find_library(LIBCSV_LIBRARY csv REQUIRED)
nudge_add_module(stats
  SOURCES design.cpp input.cpp hypothesis.cpp study.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS nudge::config Boost::headers fmt::fmt ${LIBCSV_LIBRARY})
target_include_directories(nudge_stats PRIVATE ${LIBCSV_INCLUDE_DIR})
