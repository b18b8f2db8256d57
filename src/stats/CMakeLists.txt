# Statistics of user studies (paper Sect. III-D). libcsv tokenises the CSV files.
find_package(Boost 1.74 REQUIRED)
find_path(LIBCSV_INCLUDE_DIR csv.h REQUIRED)
find_library(LIBCSV_LIBRARY csv REQUIRED)
nudge_add_module(stats
  SOURCES input.cpp hypothesis.cpp study.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::headers fmt::fmt ${LIBCSV_LIBRARY})
target_include_directories(nudge_stats PRIVATE ${LIBCSV_INCLUDE_DIR})
