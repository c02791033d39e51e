# ptsurg::config — scenario files (YAML) to validated core::sim::Scenario.
file(GLOB PTSURG_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ptsurg_config STATIC ${PTSURG_CONFIG_SOURCES})
add_library(ptsurg::config ALIAS ptsurg_config)
target_link_libraries(ptsurg_config PUBLIC ptsurg::core PRIVATE yaml-cpp fmt::fmt ptsurg_warnings)
