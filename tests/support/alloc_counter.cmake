# ptsurg_alloc_counter: the counting allocator of tests/support/alloc_counter.hpp.
# An OBJECT library, because replacement allocation functions must be linked into
# the executable itself. Included by tests/ and bench/.
if(NOT TARGET ptsurg_alloc_counter)
  add_library(ptsurg_alloc_counter OBJECT ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
  target_include_directories(ptsurg_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
endif()
