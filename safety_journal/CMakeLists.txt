# ptsurg::journal — the durable alarm journal (SQLite, WAL) and the supervisor that
# commits every batch of alarm transitions to it before returning it. Outside core/:
# it does I/O. Debian: libsqlite3-dev.
find_package(SQLite3 REQUIRED)

add_library(ptsurg_journal STATIC alarm_journal.cpp journaled_supervisor.cpp)
add_library(ptsurg::journal ALIAS ptsurg_journal)
target_include_directories(ptsurg_journal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ptsurg_journal PUBLIC ptsurg_core_safety PRIVATE SQLite::SQLite3 ptsurg_warnings)

if(BUILD_TESTING)
  # tests/journal/*_test.cpp: the journal's tests need this library, which the
  # tests/unit rule does not link, so they are registered here.
  find_package(Catch2 2.13 REQUIRED)
  include(Catch)
  file(GLOB PTSURG_JOURNAL_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/journal/*_test.cpp)
  foreach(src ${PTSURG_JOURNAL_TESTS})
    get_filename_component(stem ${src} NAME_WE)
    add_executable(test_${stem} ${src} ${PROJECT_SOURCE_DIR}/tests/support/catch_main.cpp)
    target_link_libraries(test_${stem} PRIVATE ptsurg_journal SQLite::SQLite3 Catch2::Catch2)
    catch_discover_tests(test_${stem} TEST_PREFIX "journal: ")
  endforeach()
endif()
