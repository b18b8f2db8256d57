# Small utilities without dependencies: crash-safe file writing (atomic_file.cpp) and UTF-8
# validation (header-only, nudge/util/utf8.hpp).
nudge_add_module(util
  SOURCES atomic_file.cpp)
