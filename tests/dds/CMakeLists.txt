# Tests of the DDS layer: the pure timing-QoS function, the XML profiles, the
# shared-memory cleanup, the plant's command checks and the four-process
# launcher over real DDS. Every test that talks DDS uses its own domain id and
# the ptsurg_test participant profile (shared memory + UDPv4 bound to 127.0.0.1).
find_package(Catch2 2.13 REQUIRED)
include(Catch)

function(ptsurg_dds_test name)
  cmake_parse_arguments(A "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES} $<TARGET_OBJECTS:ptsurg_catch_main>)
  target_link_libraries(${name} PRIVATE ${A_LIBS} Catch2::Catch2 ptsurg_warnings)
  target_compile_definitions(${name} PRIVATE
    PTSURG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PTSURG_TEST_SERVICE_DIR="$<TARGET_FILE_DIR:ptsurg-plant>")
  set(serial FALSE)
  if(A_SERIAL)
    set(serial TRUE)  # measures wall time: nothing else runs beside it
  endif()
  # The loop's tests run open unless they choose otherwise (tests/dds/security_test.cpp
  # does): the services refuse to start without a security choice (docs/security.md).
  catch_discover_tests(${name} TEST_PREFIX "dds: " PROPERTIES TIMEOUT 90 RUN_SERIAL ${serial}
                       ENVIRONMENT PTSURG_SECURITY=off)
endfunction()

ptsurg_dds_test(test_dds_timing_qos SOURCES timing_qos_test.cpp LIBS ptsurg::timing_qos ptsurg::config)
ptsurg_dds_test(test_dds_channel_set SOURCES channel_set_test.cpp LIBS ptsurg::plant_channels)
ptsurg_dds_test(test_dds_qos_profiles SOURCES qos_profiles_test.cpp LIBS ptsurg::services_common)
ptsurg_dds_test(test_dds_shm_cleanup SOURCES shm_cleanup_test.cpp LIBS ptsurg::launcher)
ptsurg_dds_test(test_dds_plant SOURCES plant_commands_test.cpp LIBS ptsurg::launcher ptsurg::config)
ptsurg_dds_test(test_dds_launch SOURCES launch_test.cpp LIBS ptsurg::launcher)
ptsurg_dds_test(test_dds_realtime SERIAL SOURCES realtime_test.cpp LIBS ptsurg::launcher)
ptsurg_dds_test(test_dds_supervisor SOURCES supervisor_test.cpp LIBS ptsurg::launcher ptsurg::config)
ptsurg_dds_test(test_dds_supervisor_realtime SERIAL SOURCES supervisor_realtime_test.cpp LIBS ptsurg::launcher ptsurg::config)

# `ptsurg run` through the command line (needs the ptsurg executable).
if(TARGET ptsurg)
  add_test(NAME dds.cli_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_run_cli.sh $<TARGET_FILE:ptsurg>
                                    ${PROJECT_SOURCE_DIR} 48)
  # Open: it tests the run's outputs; the secured default run is dds.cli_security's (a
  # secured start-up was seen to stall under heavy load, docs/security.md "Known issues").
  set_tests_properties(dds.cli_run PROPERTIES TIMEOUT 120 ENVIRONMENT PTSURG_SECURITY=off)
  add_test(NAME dds.cli_alarms COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_alarms_cli.sh $<TARGET_FILE:ptsurg>
                                       ${PROJECT_SOURCE_DIR} 136)
  set_tests_properties(dds.cli_alarms PROPERTIES TIMEOUT 180 ENVIRONMENT PTSURG_SECURITY=off)
  add_test(NAME dds.cli_security COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_security_cli.sh $<TARGET_FILE:ptsurg>
                                         ${PROJECT_SOURCE_DIR} 155)
  set_tests_properties(dds.cli_security PROPERTIES TIMEOUT 120)
endif()
ptsurg_dds_test(test_dds_security SOURCES security_test.cpp LIBS ptsurg::launcher ptsurg::config)

# A peer killed while its shared-memory listener is busy, and restarted.
add_executable(test_dds_shm_peer shm_peer.cpp)
target_link_libraries(test_dds_shm_peer PRIVATE ptsurg::services_common ptsurg_warnings)
ptsurg_dds_test(test_dds_shm_restart SOURCES shm_restart_test.cpp LIBS ptsurg::launcher)
target_compile_definitions(test_dds_shm_restart PRIVATE PTSURG_TEST_PEER="$<TARGET_FILE:test_dds_shm_peer>")
add_dependencies(test_dds_shm_restart test_dds_shm_peer)
