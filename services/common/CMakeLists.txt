# ptsurg::timing_qos — deadline/lifespan from the delay model (pure, no DDS).
add_library(ptsurg_timing_qos STATIC timing_qos.cpp)
add_library(ptsurg::timing_qos ALIAS ptsurg_timing_qos)
target_include_directories(ptsurg_timing_qos PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_timing_qos PUBLIC ptsurg::core PRIVATE fmt::fmt ptsurg_warnings)

# ptsurg::services_common — lifecycle, participant, listeners, checks.
add_library(ptsurg_services_common STATIC
  dds_participant.cpp dds_types.cpp sample_checks.cpp service.cpp)
add_library(ptsurg::services_common ALIAS ptsurg_services_common)
target_include_directories(ptsurg_services_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_services_common
  PUBLIC ptsurg::security ptsurg::timing_qos ptsurg::idl ptsurg::core ptsurg::config spdlog::spdlog CLI11::CLI11 fmt::fmt
  PRIVATE ptsurg_warnings)
target_compile_definitions(ptsurg_services_common
  PRIVATE PTSURG_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/ptsurg_qos.xml")
