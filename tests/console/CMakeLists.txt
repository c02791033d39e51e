# Tests of `ptsurg console` (docs/console.md): its state (no DDS, no HTTP), the HTTP
# server's refusals against a live supervisor, and a real headless browser against
# a short run. The last two start DDS participants (domains 171, 172).
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_executable(test_console_state console_state_test.cpp $<TARGET_OBJECTS:ptsurg_catch_main>)
target_link_libraries(test_console_state PRIVATE ptsurg::console_state Catch2::Catch2 ptsurg_warnings)
catch_discover_tests(test_console_state TEST_PREFIX "console: ")

if(TARGET ptsurg)
  find_program(PTSURG_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME console.http COMMAND ${PTSURG_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_http.py
                                     $<TARGET_FILE:ptsurg> ${PROJECT_SOURCE_DIR} 171)
  set_tests_properties(console.http PROPERTIES TIMEOUT 120)
  # Needs chromium, chromium-driver and python3-selenium (deploy/install.sh).
  add_test(NAME console.browser COMMAND ${PTSURG_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_console_browser.py
                                        $<TARGET_FILE:ptsurg> ${PROJECT_SOURCE_DIR} 172
                                        ${CMAKE_CURRENT_BINARY_DIR}/browser_output)
  set_tests_properties(console.browser PROPERTIES TIMEOUT 300)
endif()
