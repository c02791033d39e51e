# The Alarm topic's samples (shared with `ptsurg alarms`) and the supervisor service.
add_library(ptsurg_alarm_topic STATIC alarm_sample.cpp)
add_library(ptsurg::alarm_topic ALIAS ptsurg_alarm_topic)
target_link_libraries(ptsurg_alarm_topic PUBLIC ptsurg::idl ptsurg_core_safety PRIVATE fmt::fmt ptsurg_warnings)

ptsurg_service(supervisor main.cpp supervisor_service.cpp)
target_link_libraries(ptsurg-supervisor PRIVATE ptsurg::alarm_topic ptsurg::journal)

# `ptsurg alarms --live | ack | resume | pause-audio`: compiled into the ptsurg
# executable (as `ptsurg run`); `ptsurg alarms --journal` works without DDS.
if(TARGET ptsurg)
  target_sources(ptsurg PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/alarms_console.cpp)
  target_link_libraries(ptsurg PRIVATE ptsurg::alarm_topic)
endif()
