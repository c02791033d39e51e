# The `ptsurg` command.
file(GLOB PTSURG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ptsurg ${PTSURG_CLI_SOURCES})
target_link_libraries(ptsurg PRIVATE ptsurg::core ptsurg::config ptsurg::journal ptsurg::security CLI11::CLI11 fmt::fmt ptsurg_warnings)
target_compile_definitions(ptsurg PRIVATE PTSURG_VERSION="${PROJECT_VERSION}")
