# `ptsurg console`: the surgeon's console in a browser (docs/console.md). The state
# it keeps (no HTTP) is a library of its own, for its tests.
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# Debian builds cpp-httplib as a library (libcpp-httplib.so, pkg-config cpp-httplib).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PTSURG_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(ptsurg_console_state STATIC console_state.cpp)
add_library(ptsurg::console_state ALIAS ptsurg_console_state)
target_link_libraries(ptsurg_console_state
  PUBLIC ptsurg::services_common ptsurg::alarm_topic nlohmann_json::nlohmann_json PRIVATE ptsurg_warnings)

if(TARGET ptsurg)
  target_sources(ptsurg PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/console_server.cpp)
  target_link_libraries(ptsurg PRIVATE ptsurg::console_state PkgConfig::PTSURG_HTTPLIB Threads::Threads)
  # Source properties are per directory: set it where the ptsurg target is.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/console_server.cpp TARGET_DIRECTORY ptsurg PROPERTIES COMPILE_DEFINITIONS
    "PTSURG_CONSOLE_SOURCE_WEB_DIR=\"${PROJECT_SOURCE_DIR}/web/console\"")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/console DESTINATION share/ptsurg/web)
endif()
