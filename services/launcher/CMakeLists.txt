# ptsurg::launcher — `ptsurg run`: the four services as processes, recorded over DDS.
add_library(ptsurg_launcher STATIC launcher.cpp recorder.cpp child_process.cpp shm_cleanup.cpp)
add_library(ptsurg::launcher ALIAS ptsurg_launcher)
target_link_libraries(ptsurg_launcher PUBLIC ptsurg::services_common PRIVATE ptsurg::journal ptsurg_warnings)
target_compile_definitions(ptsurg_launcher PRIVATE PTSURG_SERVICE_BIN_DIR="${PTSURG_SERVICE_BIN_DIR}")
# The launcher starts the service executables: build them with it.
add_dependencies(ptsurg_launcher ptsurg-plant ptsurg-estimator ptsurg-controller ptsurg-supervisor)

# `ptsurg run`: compiled into the ptsurg executable so that it writes its outputs
# with the cli's own code; cli/main.cpp registers the subcommand when
# PTSURG_WITH_DDS is defined.
if(TARGET ptsurg)
  target_sources(ptsurg PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/run_command.cpp)
  target_link_libraries(ptsurg PRIVATE ptsurg::launcher)
  target_compile_definitions(ptsurg PRIVATE PTSURG_WITH_DDS=1)
endif()
