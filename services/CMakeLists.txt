# The four DDS services (thin adapters over core/) and the launcher of `ptsurg run`.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(spdlog REQUIRED)

# Service executables land side by side, where the launcher looks for them.
set(PTSURG_SERVICE_BIN_DIR ${PROJECT_BINARY_DIR}/services/bin)

function(ptsurg_service name)
  add_executable(ptsurg-${name} ${ARGN})
  target_link_libraries(ptsurg-${name} PRIVATE ptsurg::services_common ptsurg_warnings)
  set_target_properties(ptsurg-${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PTSURG_SERVICE_BIN_DIR})
endfunction()

add_subdirectory(common)
add_subdirectory(plant)
add_subdirectory(estimator)
add_subdirectory(controller)
add_subdirectory(supervisor)
add_subdirectory(launcher)
add_subdirectory(console)  # `ptsurg console`: the browser console
