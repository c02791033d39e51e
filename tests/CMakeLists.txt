find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(ptsurg_catch_main OBJECT support/catch_main.cpp)
target_link_libraries(ptsurg_catch_main PUBLIC Catch2::Catch2)
include(support/alloc_counter.cmake)

# tests/unit/<area>_test*.cpp becomes the executable test_<area>…, linked to the
# core area of that name when there is one (so an area's tests build on their
# own), otherwise to the whole of ptsurg::core and ptsurg::config.
file(GLOB PTSURG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test*.cpp)
foreach(src ${PTSURG_UNIT_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "_test.*$" "" area ${stem})
  set(exe test_${stem})
  add_executable(${exe} ${src} $<TARGET_OBJECTS:ptsurg_catch_main>
                        $<TARGET_OBJECTS:ptsurg_alloc_counter>)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  if(TARGET ptsurg_core_${area})
    target_link_libraries(${exe} PRIVATE ptsurg_core_${area} Catch2::Catch2)
  else()
    target_link_libraries(${exe} PRIVATE ptsurg::core ptsurg::config Catch2::Catch2 fmt::fmt)
  endif()
  target_compile_definitions(${exe} PRIVATE PTSURG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catch_discover_tests(${exe} TEST_PREFIX "${area}: ")
endforeach()

# Command-line tests: tests/cli/test_*.sh run the built `ptsurg` binary.
file(GLOB PTSURG_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(script ${PTSURG_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:ptsurg> ${PROJECT_SOURCE_DIR})
endforeach()

# catch_discover_tests turns a ';' in a TEST_CASE name into a list separator: ctest
# then runs a truncated filter that matches no test and "passes" without running
# anything. Four tests were silently skipped that way; this keeps it from recurring.
add_test(NAME tests.no_semicolon_in_test_case_names
         COMMAND bash -c "! grep -rnE 'TEST_CASE\\(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}'")

# The DDS-Security keystore (tests/security): libcrypto only, no DDS.
add_executable(test_security_keystore security/keystore_test.cpp $<TARGET_OBJECTS:ptsurg_catch_main>)
target_link_libraries(test_security_keystore PRIVATE ptsurg::security Catch2::Catch2 ptsurg_warnings)
catch_discover_tests(test_security_keystore TEST_PREFIX "security: ")
