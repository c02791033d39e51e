# ptsurg::config — scenario files (YAML) to validated core::sim::Scenario.
file(GLOB PTSURG_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ptsurg_config STATIC ${PTSURG_CONFIG_SOURCES})
add_library(ptsurg::config ALIAS ptsurg_config)
target_link_libraries(ptsurg_config PUBLIC ptsurg::core PRIVATE yaml-cpp fmt::fmt ptsurg_warnings)

# The alarm journal (SQLite) is the other I/O library beside the scenario loader.
# Added from here, after ptsurg::core, until the top-level CMakeLists.txt lists it;
# enable_testing() here (the top level calls it only after this directory) so that
# ctest finds the journal's tests.
if(BUILD_TESTING)
  enable_testing()
endif()
add_subdirectory(${PROJECT_SOURCE_DIR}/safety_journal ${PROJECT_BINARY_DIR}/safety_journal)
