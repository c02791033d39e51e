# `ptsurg console`: the surgeon's console in a browser (docs/console.md). The state
# it keeps (no HTTP) is a library of its own, for its tests.
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_path(PTSURG_HTTPLIB_INCLUDE_DIR httplib.h)
if(NOT PTSURG_HTTPLIB_INCLUDE_DIR)
  message(FATAL_ERROR "httplib.h not found: run deploy/install.sh (libcpp-httplib-dev)")
endif()

add_library(ptsurg_console_state STATIC console_state.cpp)
add_library(ptsurg::console_state ALIAS ptsurg_console_state)
target_link_libraries(ptsurg_console_state
  PUBLIC ptsurg::services_common ptsurg::alarm_topic nlohmann_json::nlohmann_json PRIVATE ptsurg_warnings)

if(TARGET ptsurg)
  target_sources(ptsurg PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/console_server.cpp)
  target_include_directories(ptsurg SYSTEM PRIVATE ${PTSURG_HTTPLIB_INCLUDE_DIR})
  target_link_libraries(ptsurg PRIVATE ptsurg::console_state Threads::Threads)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/console_server.cpp PROPERTIES COMPILE_DEFINITIONS
    "PTSURG_CONSOLE_SOURCE_WEB_DIR=\"${PROJECT_SOURCE_DIR}/web/console\"")
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/console DESTINATION share/ptsurg/web)
endif()
